"""The one JSON writer and reader behind every neatm file."""

import json
import stat

import pytest

from neatm.jsonio import read_versioned, write_json


class BadFile(ValueError):
    pass


def test_write_is_atomic_readable_and_refuses_nan(tmp_path):
    path = tmp_path / "a.json"
    write_json(path, {"format": "neatm.thing", "version": 1, "x": [1, 2]})
    assert json.loads(path.read_text())["x"] == [1, 2]
    assert stat.S_IMODE(path.stat().st_mode) == 0o644  # other users of a shared store can read it
    with pytest.raises(ValueError):
        write_json(path, {"x": float("nan")})
    assert json.loads(path.read_text())["x"] == [1, 2]  # a failed write leaves the old file whole
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]  # and no temp file behind


@pytest.mark.parametrize(
    "content, message",
    [
        (b'{"format": "neatm.thing", "vers', "may be truncated"),
        (b"\xff\xfe\x00binary", "binary content"),
        (b"[1, 2]", "not a neatm thing file \\(a JSON list"),
        (b'{"format": "neatm.other", "version": 1}', "not a neatm thing file \\(format 'neatm.other'\\)"),
        (b'{"format": "neatm.thing", "version": 7}', "unsupported thing version 7"),
    ],
)
def test_bad_files_get_the_callers_error_with_a_clear_message(tmp_path, content, message):
    path = tmp_path / "bad.json"
    path.write_bytes(content)
    with pytest.raises(BadFile, match=message):
        read_versioned(path, "neatm.thing", 1, BadFile)


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(BadFile, match="nowhere.json does not exist"):
        read_versioned(tmp_path / "nowhere.json", "neatm.thing", 1, BadFile)
