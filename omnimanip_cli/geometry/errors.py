"""Errors of the geometry package."""

from __future__ import annotations


class DegenerateGeometryError(ValueError):
    """The geometry holds too little to compute the result (too few faces, a point-sized object)."""
