"""The comparison of two builds' glued values (microscope_support.book.compare_builds)."""

from microscope_support.book.compare_builds import compare_glued, main


def test_numbers_within_the_tolerance_are_the_same_and_beyond_it_differ():
    before = {"ch": {"a": 1.0, "b": 2.0, "t": "x", "fig": {"mime": ["image/png"]}, "gone": 1}}
    after = {"ch": {"a": 1.0 + 1e-12, "b": 2.0 * (1 + 1e-6), "t": "x", "fig": {"mime": ["image/png"]}, "new": 2}}
    report = compare_glued(before, after, rel=1e-9)["ch"]
    assert report["common"] == 4
    assert set(report["differ"]) == {"b"}
    assert report["only_before"] == ["gone"] and report["only_after"] == ["new"]


def test_the_command_exits_1_when_a_value_differs(tmp_path):
    import json

    one, two = tmp_path / "one.json", tmp_path / "two.json"
    one.write_text(json.dumps({"ch": {"a": 1.0}}))
    two.write_text(json.dumps({"ch": {"a": 1.5}}))
    assert main([str(one), str(one)]) == 0
    assert main([str(one), str(two)]) == 1
    # a name the second build lost fails; a name it adds does not
    three = tmp_path / "three.json"
    three.write_text(json.dumps({"ch": {"a": 1.0, "new": 2.0}}))
    assert main([str(one), str(three)]) == 0
    assert main([str(three), str(one)]) == 1


def test_a_folder_without_notebooks_is_refused_not_found_equal(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main([str(empty), str(empty)]) == 2
    assert "holds no executed notebooks" in capsys.readouterr().err
