#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.scenario_disk_bistability (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

import sys

from rotorfmu_scenarios import scenario_disk_bistability

if __name__ == "__main__":
    sys.exit(scenario_disk_bistability.main())
