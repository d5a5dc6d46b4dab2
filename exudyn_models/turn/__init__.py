"""The quasi-static carved turn (Sec. 5.2)."""
from .carved_turn import CarvedTurn, CarvedTurnSolver, TurnConditions

__all__ = ["CarvedTurn", "CarvedTurnSolver", "TurnConditions"]
