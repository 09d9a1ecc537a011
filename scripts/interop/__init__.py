"""Helpers for running the quadrotor FMUs in other importers: libcosim, ecos and a
single container FMU. Used by tests/python/test_interop.py and scripts/build-container."""
