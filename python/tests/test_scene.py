"""Scenes from files, RON text and dicts: the same validation, errors naming the field."""

from pathlib import Path

import pytest

import rapier_dlo as rd

SCENES = Path(__file__).resolve().parents[2] / "scenes"


def test_every_shipped_scene_loads_from_its_file_and_from_the_package():
    for name in rd.builtin_scene_names():
        from_file = rd.Scene.load(SCENES / f"{name}.ron")
        built_in = rd.builtin_scene(name)
        assert from_file.links == built_in.links
        assert from_file.to_dict()["dlo"] == built_in.to_dict()["dlo"]


def test_a_dict_round_trips_and_ron_text_round_trips():
    scene = rd.builtin_scene("task2_cylinder_path")
    assert rd.Scene.from_dict(scene.to_dict()) == scene
    assert rd.Scene.from_ron(scene.to_ron()) == scene


def test_a_dict_can_vary_the_rope():
    d = rd.Scene().to_dict()
    d["dlo"]["length"] = 0.7
    d["dlo"]["mass"] = {"Total": 0.06}
    scene = rd.Scene.from_dict(d)
    assert scene.to_dict()["dlo"]["length"] == pytest.approx(0.7)


@pytest.mark.parametrize(
    "change, field",
    [
        (lambda d: d["dlo"].update(links=0), "dlo.links"),
        (lambda d: d["dlo"].update(radius=0.2), "dlo.radius"),
        (lambda d: d["dlo"].update(lenght=0.5), "lenght"),
        (lambda d: d["dlo"].update(length="long"), "dlo.length"),
        (lambda d: d.update(control_rate_hz=-1.0), "control_rate_hz"),
        (lambda d: d["dlo"].update(mass={"Heavy": 1.0}), "dlo.mass"),
        (lambda d: d.update(dlo=[12, 0.4]), "dlo"),
        (lambda d: d["physics"].update(gravity="down"), "physics.gravity"),
    ],
)
def test_an_invalid_dict_raises_a_value_error_naming_the_field(change, field):
    d = rd.Scene().to_dict()
    change(d)
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        rd.Scene.from_dict(d)


def test_a_malformed_file_names_the_line_and_a_missing_file_is_an_os_error(tmp_path):
    bad = tmp_path / "bad.ron"
    bad.write_text("(dlo: (links: 12,, length: 0.4))")
    with pytest.raises(ValueError, match="bad.ron:1"):
        rd.Scene.load(bad)
    with pytest.raises(OSError, match="missing.ron"):
        rd.Scene.load(tmp_path / "missing.ron")


def test_the_same_invalid_rope_fails_alike_as_text_and_as_dict():
    with pytest.raises(ValueError, match="dlo.radius"):
        rd.Scene.from_ron("(dlo: (links: 20, length: 0.5, radius: 0.2))")
    d = rd.Scene().to_dict()
    d["dlo"]["radius"] = 0.2
    with pytest.raises(ValueError, match="dlo.radius"):
        rd.Scene.from_dict(d)


def test_an_unknown_built_in_scene_lists_the_known_ones():
    with pytest.raises(ValueError, match="task1_fixed_target"):
        rd.builtin_scene("task9")
