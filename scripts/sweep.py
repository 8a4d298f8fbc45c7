#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.sweep (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

import sys

from rotorfmu_scenarios import sweep

if __name__ == "__main__":
    sys.exit(sweep.main())
