"""Least-squares fitting with intervals and identifiability, shared by every domain."""
from .least_squares import FitError, fit_least_squares
from .result import Estimate, FitResult, Parameter, estimates_from_jacobian

__all__ = ["Estimate", "FitError", "FitResult", "Parameter", "estimates_from_jacobian", "fit_least_squares"]
