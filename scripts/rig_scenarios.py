#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.rig_scenarios (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

import sys

from rotorfmu_scenarios import rig_scenarios

if __name__ == "__main__":
    sys.exit(rig_scenarios.main())
