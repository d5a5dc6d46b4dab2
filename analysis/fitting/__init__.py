"""Least-squares fitting with intervals and identifiability, shared by every domain."""
from .least_squares import FitError, fit_least_squares
from .profile import ProfileLikelihood, profile_likelihood
from .result import Estimate, FitResult, Parameter, estimates_from_jacobian

__all__ = ["Estimate", "FitError", "FitResult", "Parameter", "ProfileLikelihood", "estimates_from_jacobian",
           "fit_least_squares", "profile_likelihood"]
