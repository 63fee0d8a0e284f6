"""Every use of viser's private API in the designer, in one place.

viser 1.1 offers no public hook for two things the designer needs:

* refusing an upload by its declared size before viser buffers it (a preset
  is small; a browser may announce gigabytes): viser keeps an upload's parts
  in ``GuiApi._current_file_upload_states`` from its
  ``FileTransferStartUpload`` message on, so a second handler of that
  message, registered on the same websocket interface after viser's own,
  drops the entry when the size is too large;
* posing a URDF cheaply every frame: ``ViserUrdf`` keeps one scene frame per
  URDF joint (``_joint_frames``, in the order of ``_joint_map_values``),
  which :class:`app.urdf_view.UrdfPoser` assigns directly instead of walking
  the URDF's scene graph in ``update_cfg``;
* speaking viser's websocket protocol from Python, for the test and benchmark
  client :mod:`gait_designer.testing.viser_client` (``messages``).

``tests/test_viser_internals.py`` checks that each name used here exists with
the expected shape, so that a viser upgrade that changes them fails there,
loudly, rather than somewhere in the designer.
"""
from __future__ import annotations

from typing import Any

import viser
from viser import _messages
from viser.extras import ViserUrdf

#: viser's wire-protocol message classes, for the Python test client (:mod:`gait_designer.testing.viser_client`)
messages = _messages

#: the viser message that announces an upload (fields ``transfer_uuid``, ``size_bytes``)
UPLOAD_START = _messages.FileTransferStartUpload


def upload_states(owner: viser.ViserServer | viser.ClientHandle) -> dict[str, Any]:
    """viser's buffers of the uploads in progress to ``owner``'s GUI, by transfer id."""
    return owner.gui._current_file_upload_states


def websocket_interface(owner: viser.ViserServer | viser.ClientHandle) -> Any:
    """The websocket interface whose handlers see ``owner``'s incoming messages (the one its GUI listens on)."""
    return owner._websock_server if isinstance(owner, viser.ViserServer) else owner._websock_connection


def limit_uploads(owner: viser.ViserServer | viser.ClientHandle, max_bytes: int) -> dict[str, int]:
    """Drop uploads to ``owner``'s GUI that declare more than ``max_bytes``, before any part is kept.

    Returns the per-input allowances: ``caps[component_uuid(handle)] = n`` lets that upload button take up to
    ``n`` bytes instead.  (The size of a finished upload is checked again by whoever reads it.)
    """
    states = upload_states(owner)
    caps: dict[str, int] = {}

    def refuse(client_id: int, message: _messages.FileTransferStartUpload) -> None:
        if message.size_bytes > caps.get(message.source_component_uuid, max_bytes):
            states.pop(message.transfer_uuid, None)

    websocket_interface(owner).register_handler(UPLOAD_START, refuse)
    return caps


def component_uuid(handle: Any) -> str:
    """The wire id of a GUI input (what an upload's ``source_component_uuid`` names)."""
    return handle._impl.uuid


def urdf_joint_frames(viewer: ViserUrdf) -> list[tuple[Any, viser.SceneNodeHandle]]:
    """(yourdfpy joint, the viewer's scene frame below that joint) for every joint of ``viewer``'s URDF."""
    joints, frames = viewer._joint_map_values, viewer._joint_frames
    if len(joints) != len(frames):
        raise RuntimeError(f"viser's ViserUrdf has {len(frames)} joint frames for {len(joints)} joints; "
                           "app/viser_internals.py does not match this viser version")
    return list(zip(joints, frames))
