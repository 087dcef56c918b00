"""Visual prompting: Set-of-Mark overlays, labelled Cartesian grids, principal-axis arrows (RGB uint8)."""
