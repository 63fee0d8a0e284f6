"""Robots uploaded from a browser tab: safe unpacking, inference, the tab's own Robot list, cleanup on close."""
from __future__ import annotations

import io
import re
import stat
import zipfile
from pathlib import Path

import pytest
from conftest import wait_until

from gait_designer.app import session_robots
from gait_designer.app.robot_upload import MAX_FILES, MAX_UPLOAD_BYTES, UploadError, unpack_robot
from gait_designer.app.viser_internals import upload_states
from gait_designer.testing.viser_client import FakeTab

ROOT = Path(__file__).resolve().parent.parent
VARIANTS = ROOT / "tests" / "data" / "variants"


def _zip(files: dict[str, bytes], *, links: dict[str, str] | None = None) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for name, data in files.items():
            z.writestr(name, data)
        for name, target in (links or {}).items():
            info = zipfile.ZipInfo(name)
            info.external_attr = (stat.S_IFLNK | 0o777) << 16
            z.writestr(info, target)
    return buf.getvalue()


def _folder_zip(folder: Path, prefix: str = "") -> bytes:
    return _zip({prefix + p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()})


def test_a_zipped_urdf_folder_with_package_meshes_is_inferred_and_loads(tmp_path):
    up = unpack_robot("bot.zip", _folder_zip(VARIANTS / "package_meshes", "my_bot/"), tmp_path)
    assert up.inferred and up.folder.name == "my_bot" and up.folder.parent.parent == tmp_path
    assert up.robot.name == "package_meshes" and (up.robot.sole_length, up.robot.sole_width) == (0.075, 0.06)
    assert "[legs.left]" in up.toml_text and (up.folder / "robot.toml").read_text() == up.toml_text


def test_a_bare_urdf_upload_is_inferred(tmp_path):
    up = unpack_robot("robot.urdf", (VARIANTS / "renamed_negated" / "robot.urdf").read_bytes(), tmp_path)
    assert up.robot.legs["left"].joints[0] == "LLEG_JOINT0"


BAD = {
    "dotdot.zip": (lambda: _zip({"../evil.urdf": b"<robot/>"}), "'..'"),
    "absolute.zip": (lambda: _zip({"/etc/evil.urdf": b"<robot/>"}), "absolute"),
    "link.zip": (lambda: _zip({"robot.urdf": b"<robot name='x'/>"}, links={"mesh.stl": "/etc/passwd"}), "link"),
    "many.zip": (lambda: _zip({f"f{i}.txt": b"x" for i in range(MAX_FILES + 1)}), "files"),
    "notes.txt": (lambda: b"hello", ".urdf file or a .zip"),
    "broken.zip": (lambda: b"PK\x03\x04 not really", "zip"),
    "laughs.urdf": (lambda: b'<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaa">]><robot name="&a;"/>', "entities"),
    "mesh_out.zip": (lambda: _zip({"robot.urdf": re.sub(r'<box size="0.075 0.06 0.006"\s*/>',
                                                        '<mesh filename="../../../etc/passwd"/>',
                                                        (VARIANTS / "conventional" / "robot.urdf").read_text(),
                                                        count=1).encode()}), "outside"),
    "mesh_missing.zip": (lambda: _zip({"robot.urdf": (VARIANTS / "package_meshes" / "robot.urdf").read_bytes()}),
                         "not in the upload"),
    "toml_out.zip": (lambda: _zip({"robot.urdf": (VARIANTS / "conventional" / "robot.urdf").read_bytes(),
                                   "robot.toml": b'name = "x"\nurdf = "/etc/hosts.urdf"\n'}), "URDF"),
}


@pytest.mark.parametrize("name", BAD)
def test_hostile_uploads_are_refused_in_words_and_leave_nothing(tmp_path, name):
    make, words = BAD[name]
    with pytest.raises(UploadError) as exc:
        unpack_robot(name, make(), tmp_path)
    assert words in str(exc.value), str(exc.value)
    assert list(tmp_path.iterdir()) == []


def test_an_oversized_upload_is_refused_before_it_is_read(tmp_path):
    with pytest.raises(UploadError, match="cap"):
        unpack_robot("big.zip", b"\0" * (MAX_UPLOAD_BYTES + 1), tmp_path)


def test_a_tab_adds_a_robot_only_it_sees_edits_it_and_its_files_go_with_it(toy_server):
    tabs = [FakeTab(toy_server.port), FakeTab(toy_server.port)]
    first, second = toy_server.wait_for_sessions(2)
    try:
        first.wait_idle(30)
        label = session_robots.add_robot(first, "bot.zip", _folder_zip(VARIANTS / "conventional"), None)
        assert label == "conventional (uploaded)"
        plan = first.wait_idle(30)
        assert first.robot.name == "conventional" and plan.robot == "conventional"
        assert label in first.panel.robot.options and label not in second.panel.robot.options
        assert first.panel.robot_files.folder.visible and "[legs.left]" in first.panel.robot_files.text.value
        second.select_robot(label)                      # not in the second tab's list: ignored
        assert second.robot.name == "mk3"
        # an edit that breaks the file is refused in words and the robot stays; a good one applies
        robot = first.robot
        assert not session_robots.apply_robot_toml(first, "name = [", None)
        assert first.robot is robot and "not applied" in first.last_error
        text = first.panel.robot_files.text.value.replace('name = "conventional"', 'name = "student bot"')
        assert session_robots.apply_robot_toml(first, text, None)
        assert first.wait_idle(30).robot == "student bot"
        scratch = first.tab_robots._scratch
        assert scratch is not None and scratch.is_dir()
        for t in tabs:             # which tab is which session is up to the connection order: close both
            t.close()
        wait_until(lambda: not scratch.exists())
    finally:
        for t in tabs:
            t.close()


def test_a_robot_upload_may_be_larger_than_a_preset_but_not_than_its_cap(toy_server):
    tab = FakeTab(toy_server.port)
    try:
        (session,) = toy_server.wait_for_sessions(1)
        states = upload_states(session.target)
        big = tab.start_upload("Add robot", "huge.zip", MAX_UPLOAD_BYTES + 1, part_count=100)
        ok = tab.start_upload("Add robot", "bot.zip", 1_000_000, part_count=10)
        wait_until(lambda: ok in states)
        assert big not in states
    finally:
        tab.close()
