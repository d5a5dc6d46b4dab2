"""Experiments of the diagnosis that run the flexible ski (shared/CASES.md ``ski_load``)."""
