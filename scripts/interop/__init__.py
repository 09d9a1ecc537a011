"""Helpers for running the quadrotor FMUs in other importers (issue 9): libcosim, ecos and a
single container FMU. Used by tests/python/test_interop.py and scripts/build-container."""
