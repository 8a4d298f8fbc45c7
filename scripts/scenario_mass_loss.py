#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.scenario_mass_loss (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

import sys

from rotorfmu_scenarios import scenario_mass_loss

if __name__ == "__main__":
    sys.exit(scenario_mass_loss.main())
