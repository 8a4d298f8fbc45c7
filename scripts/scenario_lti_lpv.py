#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.scenario_lti_lpv (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

import sys

from rotorfmu_scenarios import scenario_lti_lpv

if __name__ == "__main__":
    sys.exit(scenario_lti_lpv.main())
