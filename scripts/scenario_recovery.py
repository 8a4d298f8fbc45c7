#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.scenario_recovery (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

import sys

from rotorfmu_scenarios import scenario_recovery

if __name__ == "__main__":
    sys.exit(scenario_recovery.main())
