"""The table's colour model: shading keeps a reading table-coloured; another hue is unlike it, grey is not."""

import numpy as np

from omnimanip_cli.perception.table_colour import TableColour, chromaticity


def test_a_shaded_table_reading_is_the_table_and_a_green_one_is_not() -> None:
    rng = np.random.default_rng(0)
    table = np.clip(np.array([0.67, 0.60, 0.50]) + rng.normal(0.0, 0.01, (500, 3)), 0, 1)
    model = TableColour.fit(table, sigmas=5.0, min_tolerance=0.02, min_saturation=0.03)
    assert model is not None
    shadow = 0.6 * np.array([[0.67, 0.60, 0.50]])  # the table in an object's shadow
    green, grey = np.array([[0.22, 0.54, 0.26]]), np.array([[0.55, 0.55, 0.58]])
    assert not model.unlike(shadow)[0]
    assert model.unlike(green)[0]
    assert not model.unlike(grey)[0]  # a shadow on the table or a white object's shaded foot may read grey
    assert model.unlike(table).mean() < 0.01


def test_too_few_table_readings_give_no_model_and_black_reads_as_grey() -> None:
    assert TableColour.fit(np.ones((10, 3)), 5.0, 0.02, 0.03) is None
    assert np.allclose(chromaticity(np.zeros((1, 3))), [[1 / 3, 1 / 3]])


def test_a_table_coloured_reading_is_like_the_table_and_a_white_or_green_one_is_not() -> None:
    rng = np.random.default_rng(1)
    table = np.clip(np.array([0.75, 0.67, 0.56]) + rng.normal(0.0, 0.01, (500, 3)), 0, 1)
    model = TableColour.fit(table, sigmas=5.0, min_tolerance=0.02, min_saturation=0.03)
    assert model is not None
    assert model.like(table).mean() > 0.99
    assert model.like(0.6 * np.array([[0.75, 0.67, 0.56]]))[0]  # shaded, the same chromaticity
    white, green = np.array([[0.9, 0.9, 0.9]]), np.array([[0.22, 0.54, 0.26]])
    assert not model.like(white)[0]  # nearer grey than the table: a white object's foot stays an object's
    assert not model.like(green)[0]


def test_raised_is_a_table_coloured_reading_within_the_height_band() -> None:
    model = TableColour(np.array([0.38, 0.34]), 0.02, 0.03)
    beige, green = [0.67, 0.60, 0.50], [0.22, 0.54, 0.26]
    colors = np.array([beige, beige, beige, green])
    h = np.array([0.005, 0.007, 0.009, 0.007])
    # under the band, in it, over it (table-coloured), in it but an object's colour
    assert model.raised(colors, h, 0.006, 0.008).tolist() == [False, True, False, False]
