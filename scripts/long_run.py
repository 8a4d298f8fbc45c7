#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.long_run (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

import sys

from rotorfmu_scenarios import long_run

if __name__ == "__main__":
    sys.exit(long_run.main())
