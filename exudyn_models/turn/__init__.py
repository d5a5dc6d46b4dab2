"""The quasi-static carved turn (Sec. 5.2).

The conditions' declarations (:mod:`.knobs`) import no numpy; the solver is
imported on first use, so that the command line reads the declarations while it
builds its parser without importing numpy.
"""
__all__ = ["CarvedTurn", "CarvedTurnSolver", "TurnConditions"]


def __getattr__(name: str):
    if name in __all__:
        from . import carved_turn

        return getattr(carved_turn, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
