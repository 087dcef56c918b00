import numpy as np

from omnimanip_cli.perception.clustering import euclidean_clusters, merge_through_unseen, split_stacked
from omnimanip_cli.perception.synthetic import box, cylinder


def test_two_separate_blobs_are_two_clusters_largest_first():
    rng = np.random.default_rng(0)
    a = rng.normal(0, 0.003, (200, 3))
    b = rng.normal(0, 0.003, (100, 3)) + [0.2, 0, 0]
    clusters = euclidean_clusters(np.concatenate([a, b]), eps=0.02)
    assert [len(c.indices) for c in clusters] == [200, 100]
    assert clusters[1].indices.min() == 200


def test_split_stacked_separates_a_cup_from_its_dish():
    dish = np.asarray(box(0.16, 0.16, 0.015).sample(3000))
    cup = np.asarray(cylinder(0.03, 0.08).sample(2000)) + [0, 0, 0.015]
    pts = np.concatenate([dish, cup])
    colors = np.concatenate([np.tile([0.1, 0.2, 0.8], (len(dish), 1)), np.tile([0.9, 0.8, 0.1], (len(cup), 1))])
    parts = split_stacked(pts, colors, pts[:, 2], pts[:, :2], eps=0.012, min_points=30)
    assert len(parts) == 2
    upper, support = parts
    assert np.all(upper >= len(dish)) and np.all(support < len(dish))


def test_split_stacked_keeps_a_same_coloured_or_tall_stack():
    base = np.asarray(cylinder(0.04, 0.03).sample(2000))
    cap = np.asarray(cylinder(0.022, 0.014).sample(800)) + [0, 0, 0.03]
    pts = np.concatenate([base, cap])
    colors = np.concatenate([np.tile([0.5, 0.5, 0.5], (len(base), 1)), np.tile([0.9, 0.1, 0.1], (len(cap), 1))])
    assert len(split_stacked(pts, colors, pts[:, 2], pts[:, :2], eps=0.012, min_points=30)) == 1


def _two_pieces(gap: float, second_colour=(0.6, 0.2, 0.6)):
    rng = np.random.default_rng(0)
    a = rng.uniform([0.0, 0.0, 0.0], [0.05, 0.05, 0.1], (200, 3))
    b = rng.uniform([0.05 + gap, 0.0, 0.0], [0.1 + gap, 0.05, 0.1], (200, 3))
    colors = np.concatenate([np.tile([0.6, 0.2, 0.6], (200, 1)), np.tile(second_colour, (200, 1))])
    return np.concatenate([a, b]), colors, [np.arange(200), np.arange(200, 400)]


def test_pieces_with_a_hidden_gap_join_but_not_across_seen_space_or_colours():
    hidden = lambda w: np.zeros(len(w), bool)  # noqa: E731  nobody saw the gap
    seen = lambda w: np.ones(len(w), bool)  # noqa: E731  a camera saw through it
    pts, cols, groups = _two_pieces(0.04)
    assert [len(g) for g in merge_through_unseen(pts, cols, groups, hidden, max_gap=0.07)] == [400]
    assert len(merge_through_unseen(pts, cols, groups, seen, max_gap=0.07)) == 2
    pts, cols, groups = _two_pieces(0.04, second_colour=(0.2, 0.6, 0.2))
    assert len(merge_through_unseen(pts, cols, groups, hidden, max_gap=0.07)) == 2
    pts, cols, groups = _two_pieces(0.10)
    assert len(merge_through_unseen(pts, cols, groups, hidden, max_gap=0.07)) == 2


def test_pieces_of_different_colour_join_only_through_a_narrow_gap_hidden_from_every_camera():
    # a laptop's white base and its dark-blue screen seen apart (chroma step 0.12), 4 cm between them
    hidden = lambda w: np.zeros(len(w), bool)  # noqa: E731
    seen = lambda w: np.ones(len(w), bool)  # noqa: E731
    kw = {"max_gap": 0.07, "colour_gap": 0.06, "colour_chroma_step": 0.22, "colour_free_share": 0.08}
    pts, cols, groups = _two_pieces(0.04, second_colour=(0.3, 0.3, 0.45))
    cols[:200] = [0.85, 0.85, 0.85]
    assert len(merge_through_unseen(pts, cols, groups, hidden, max_gap=0.07)) == 2  # one colour only
    assert [len(g) for g in merge_through_unseen(pts, cols, groups, hidden, **kw)] == [400]
    assert len(merge_through_unseen(pts, cols, groups, seen, **kw)) == 2
    pts, cols, groups = _two_pieces(0.065, second_colour=(0.3, 0.3, 0.45))  # wider than colour_gap
    cols[:200] = [0.85, 0.85, 0.85]
    assert len(merge_through_unseen(pts, cols, groups, hidden, **kw)) == 2
    pts, cols, groups = _two_pieces(0.04, second_colour=(0.2, 0.6, 0.2))  # purple and green: two objects
    assert len(merge_through_unseen(pts, cols, groups, hidden, **kw)) == 2


def test_split_stacked_keeps_a_panel_standing_beside_a_slabs_edge():
    # a laptop: a white base 2 cm thick, its dark screen rising from just behind the back edge, leaning back
    base = np.asarray(box(0.30, 0.16, 0.02).sample(3000))  # y -0.08..0.08, z 0..0.02
    screen = np.asarray(box(0.30, 0.01, 0.22).sample(2000))
    screen[:, 1] += 0.09 + 0.25 * screen[:, 2]
    screen[:, 2] += 0.02
    pts = np.concatenate([base, screen])
    colors = np.concatenate([np.tile([0.85, 0.85, 0.85], (len(base), 1)), np.tile([0.1, 0.15, 0.4], (len(screen), 1))])
    assert len(split_stacked(pts, colors, pts[:, 2], pts[:, :2], eps=0.012, min_points=30)) == 1
    # the same screen standing on the base's middle is an object on a support
    pts = np.concatenate([base, screen - [0.0, 0.14, 0.0]])
    assert len(split_stacked(pts, colors, pts[:, 2], pts[:, :2], eps=0.012, min_points=30)) == 2
