"""hedge.render and the figure options it shares with `hedge render` (docs/figures.md): sizes,
title, routes, min_route_probability, layout, and the refusals."""
import struct

import pytest

import hedge
from conftest import SCENARIOS


@pytest.fixture(scope="module")
def fig14():
    return hedge.plan(SCENARIOS / "thesis_fig14.yaml")


def png_size(path):
    data = open(path, "rb").read(24)
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def dashed(path):
    """Dashed strokes in an SVG: the route arrows (finish orders are solid), plus the legend's
    and the shading's own, which do not depend on the route options."""
    return open(path).read().count("stroke-dasharray")


def test_sizes_reach_the_figure(fig14, tmp_path):
    # One journal column: 252 x 180 pt needs font_scale 0.5 (the layout wants 480 x 360 units).
    pdf = hedge.render(fig14, tmp_path / "col.pdf", width=252, height=180, font_scale=0.5,
                       title="")
    assert b"/MediaBox [ 0 0 252 180 ]" in open(pdf, "rb").read()
    slide = hedge.render(fig14, tmp_path / "slide.png", width=1920, height=1080, font_scale=2)
    assert png_size(slide) == (1920, 1080)
    with pytest.raises(ValueError, match="width = 252"):
        hedge.render(fig14, tmp_path / "bad.pdf", width=252, height=180)
    assert not (tmp_path / "bad.pdf").exists()


def test_title_default_named_and_empty_differ(fig14, tmp_path):
    default = open(hedge.render(fig14, tmp_path / "a.png"), "rb").read()
    none = open(hedge.render(fig14, tmp_path / "b.png", title=""), "rb").read()
    named = open(hedge.render(fig14, tmp_path / "c.png", title="Figure 3"), "rb").read()
    assert len({default, none, named}) == 3
    # The same options draw the same figure (so the differences are the titles').
    assert open(hedge.render(fig14, tmp_path / "d.png", title=""), "rb").read() == none


def test_routes_and_min_route_probability(fig14, tmp_path):
    each = dashed(hedge.render(fig14, tmp_path / "each.svg", routes="each"))
    summed = dashed(hedge.render(fig14, tmp_path / "sum.svg", routes="per-destination"))
    # Two robots and two destinations: at most 4 summed arrows, while experiment 4 (fig14) has
    # routes from several knowledge states to one destination: aggregating drops arrows.
    assert summed < each
    # No robot completes anything with certainty (each can fail before the end), so a threshold
    # of 1 leaves out every summed arrow; the dashes that remain are not routes.
    none = dashed(hedge.render(fig14, tmp_path / "none.svg", routes="per-destination",
                               min_route_probability=1.0))
    assert none < summed
    assert dashed(hedge.render(fig14, tmp_path / "none2.svg", routes="per-destination",
                               min_route_probability=1.0, layout="single")) == none


def test_layout_per_robot_draws_every_segment_once(fig14, tmp_path):
    # render.h: each decision node's segment per alive robot is the only bevel-joined stroke;
    # one map per robot draws each robot's on its own map, so the count is the same.
    expected = sum(len(fig14.nodes[n].alive) for n in fig14.decision_nodes)
    single = hedge.render(fig14, tmp_path / "single.svg", layout="single")
    per_robot = hedge.render(fig14, tmp_path / "per_robot.svg", layout="per-robot")
    assert open(single).read().count("stroke-linejoin:bevel") == expected
    assert open(per_robot).read().count("stroke-linejoin:bevel") == expected
    a = open(hedge.render(fig14, tmp_path / "single.png", layout="single"), "rb").read()
    b = open(hedge.render(fig14, tmp_path / "per_robot.png", layout="per-robot"), "rb").read()
    assert a != b
    # auto is one map below RenderOptions::kPerRobotFrom (9) robots.
    assert open(hedge.render(fig14, tmp_path / "auto.png"), "rb").read() == a


def test_bad_options_are_named(fig14, tmp_path):
    with pytest.raises(ValueError, match="routes = 'bogus'"):
        hedge.render(fig14, tmp_path / "x.png", routes="bogus")
    with pytest.raises(ValueError, match="layout = 'grid'"):
        hedge.render(fig14, tmp_path / "x.png", layout="grid")
    with pytest.raises(ValueError, match="font_scale"):
        hedge.render(fig14, tmp_path / "x.png", font_scale=0)
    with pytest.raises(TypeError):
        hedge.render(fig14, tmp_path / "x.png", colour="red")
    assert not (tmp_path / "x.png").exists()
