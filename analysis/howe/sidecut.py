"""Howe's geometric turn radii of a carved turn (Mössner Sec. 4.2.2 and 5.1).

An edged ski pressed onto a plane bends until its whole edge touches; the
projected edge is (nearly) a circle.  On a rigid plane its radius is
r = R cos(phi) (Eq. 5.3 = Eq. 4.10); where the ski penetrates the snow the
waist sinks deeper than shovel and tail and the radius shrinks (Eq. 5.4 = 4.9).

Two notations meet here.  Chapter 4 writes the sidecut T (Eq. 4.6), contact
length K, edge angle theta and the depth difference d measured *normal to the
snow surface* (Fig. 4.2a, Eq. 4.7-4.9); chapter 5 writes D, L, phi and the
penetration difference e measured *normal to the running surface* (Eq. 5.4).
The two soft-snow formulas are the same with d = e cos(phi), since the edge's
sideways shift is d tan(phi) = e sin(phi).  All lengths in m, angles in rad.
"""
from __future__ import annotations

import numpy as np

from ._checks import angle_array, length_array, positive_array


def sidecut_depth(shovel_width, waist_width, tail_width):
    """Sidecut T = D = (S + H - 2 M) / 4 [m] from the three widths (Eq. 4.6 = 5.1)."""
    S = positive_array(shovel_width, "shovel_width")
    M = positive_array(waist_width, "waist_width")
    H = positive_array(tail_width, "tail_width")
    return (S + H - 2.0 * M) / 4.0


def ski_radius(contact_length, sidecut, *, exact: bool = False):
    """Ski (sidecut) radius r_S = R = L^2 / (8 D) [m] (Eq. 4.10, 5.2).

    ``exact=True`` keeps the neglected D^2: R = (L^2/4 + D^2) / (2 D), the circle
    through (+-L/2, D) touching the waist (text before Eq. 5.2 and 4.9).
    """
    L = positive_array(contact_length, "contact_length")
    D = positive_array(sidecut, "sidecut")
    if exact:
        return (L ** 2 / 4.0 + D ** 2) / (2.0 * D)
    return L ** 2 / (8.0 * D)


def turn_radius_hard(ski_radius, edge_angle):
    """Turn radius on a rigid plane r_hard = R cos(phi) [m] (Eq. 5.3 = Eq. 4.10, r_H)."""
    R = positive_array(ski_radius, "ski_radius")
    phi = angle_array(edge_angle, "edge_angle", lower=0.0)
    return R * np.cos(phi)


def turn_radius_soft(ski_radius, sidecut, penetration, edge_angle):
    """Turn radius on snow r_soft = R cos(phi) / (1 + (e/D) sin(phi) cos(phi)) [m] (Eq. 5.4).

    ``penetration`` e is how much deeper the waist edge penetrates than shovel and
    tail, measured normal to the running surface (Fig. 5.4); e = 0 gives Eq. 5.3.
    """
    R = positive_array(ski_radius, "ski_radius")
    D = positive_array(sidecut, "sidecut")
    e = length_array(penetration, "penetration")
    phi = angle_array(edge_angle, "edge_angle", lower=0.0)
    return R * np.cos(phi) / (1.0 + (e / D) * np.sin(phi) * np.cos(phi))


def penetration_from_turn_radius(ski_radius, sidecut, turn_radius, edge_angle):
    """The penetration difference e [m] that makes Eq. 5.4 give ``turn_radius``
    (Eq. 5.4 solved for e).  Used to read the e behind a published r_soft."""
    R = positive_array(ski_radius, "ski_radius")
    D = positive_array(sidecut, "sidecut")
    r = positive_array(turn_radius, "turn_radius")
    phi = angle_array(edge_angle, "edge_angle", lower=0.0)
    return D * (R * np.cos(phi) / r - 1.0) / (np.sin(phi) * np.cos(phi))


def depth_difference(shovel_depth, waist_depth, tail_depth):
    """d = (2 d_M - d_S - d_H) / 2 [m]: how much deeper the waist sits than the mean
    of shovel and tail (Eq. 4.8)."""
    d_S, d_M, d_H = (length_array(a, n) for a, n in ((shovel_depth, "shovel_depth"),
                                                     (waist_depth, "waist_depth"), (tail_depth, "tail_depth")))
    return (2.0 * d_M - d_S - d_H) / 2.0


def edge_offset(sidecut, depth, edge_angle):
    """b = T / cos(theta) + d tan(theta) [m]: the projected bow of the edge between
    shovel and waist on the slope (Eq. 4.7); d is measured normal to the snow surface."""
    T = positive_array(sidecut, "sidecut")
    d = length_array(depth, "depth")
    theta = angle_array(edge_angle, "edge_angle", lower=0.0)
    return T / np.cos(theta) + d * np.tan(theta)


def turn_radius_soft_snow_depth(contact_length, sidecut, depth, edge_angle):
    """r = K^2 cos(theta) / (8 (T + d sin(theta))) [m] (Eq. 4.9): K^2/(8 b) with b of
    Eq. 4.7, the b^2 term neglected; ``depth`` d normal to the snow surface
    (e.g. from Eq. 4.8).  Equal to Eq. 5.4 with e = d / cos(theta)."""
    K = positive_array(contact_length, "contact_length")
    return K ** 2 / (8.0 * edge_offset(sidecut, depth, edge_angle))
