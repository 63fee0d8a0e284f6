"""The panel's own robots: "Add robot" (a URDF or a zipped robot folder) and the uploaded robot's robot.toml."""
from __future__ import annotations

from typing import Any

import viser

from gait_designer.app.robot_upload import UploadedRobot

NOTE_INFERRED = ("Inferred from the URDF by `robot init`: check the legs and the sole, edit, then **Apply**. "
                 "Only this tab sees this robot; its files are removed when the tab closes.")
NOTE_UPLOADED = "The robot.toml as uploaded. Edit and **Apply**; only this tab sees this robot."


class RobotFilesView:
    """The "Add robot" upload button and, for an uploaded robot, its robot.toml: shown, editable, downloadable."""

    def __init__(self, gui: viser.GuiApi):
        self.upload = gui.add_upload_button(
            "Add robot", icon=viser.Icon.UPLOAD, mime_type=".urdf,.zip,application/zip,application/xml,text/xml",
            hint="a URDF, or a zip of a robot folder (URDF, meshes, optional robot.toml); only this tab sees it")
        self.folder = gui.add_folder("Robot file", expand_by_default=True, visible=False)
        with self.folder:
            self.note = gui.add_markdown("")
            self.text = gui.add_text("robot.toml", "", multiline=True, hint="the robot folder's robot.toml")
            self.apply = gui.add_button("Apply robot.toml", icon=viser.Icon.CHECK,
                                        hint="reload the robot with this robot.toml (a bad file is refused in words)")
            self.download = gui.add_button("Download robot.toml", icon=viser.Icon.DOWNLOAD,
                                           hint="save this robot.toml beside your URDF")

    def show(self, entry: UploadedRobot | None) -> None:
        """Show ``entry``'s robot.toml, or hide the folder for a robot that was not uploaded."""
        self.folder.visible = entry is not None
        if entry is not None:
            self.note.content = NOTE_INFERRED if entry.inferred else NOTE_UPLOADED
            self.text.value = entry.toml_text

    def wire(self, intents: Any) -> None:
        """Uploads and clicks → ``intents.add_robot``, ``apply_robot_toml``, ``download_robot_toml``."""
        self.upload.on_upload(lambda event: intents().add_robot(self.upload.value.name, self.upload.value.content,
                                                                event.client))
        self.apply.on_click(lambda event: intents().apply_robot_toml(str(self.text.value), event.client))
        self.download.on_click(lambda event: intents().download_robot_toml(event.client))
