"""The ``skisnow`` command line: argument parsing, printing and exit codes only."""
__version__ = "0.1.0"
