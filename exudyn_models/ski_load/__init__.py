"""Experiments of the diagnosis that run the flexible ski (docs/cases.md ``ski_load``)."""
