#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.make_reference (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

from rotorfmu_scenarios import make_reference

if __name__ == "__main__":
    make_reference.main()
