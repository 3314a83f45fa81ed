"""rviz with the ground station's config under its own Xvfb, for the rostest checkers.

Xvfb picks a free display itself (-displayfd: never one in use); rviz runs with software GL,
its HOME in a temporary directory (its recent-config list stays out of the user's home), its
log in a file (rosconsole would buffer it until exit), and the operator panel signs its actions
with key 2 of the key file the launch created (/command_link/key_file). stop() stops both.
"""
import os
import shutil
import subprocess
import sys
import tempfile

import rospy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from process_group import stop_group  # noqa: E402


class RvizSession:
    def __init__(self, config, node_name):
        self.config = config
        self.node_name = node_name.lstrip("/")
        self.workdir = tempfile.mkdtemp(prefix="rviz_session_")
        self.log_path = os.path.join(self.workdir, "rviz.log")
        self.xvfb = None
        self.rviz = None
        self.display = None

    def start(self):
        read_fd, write_fd = os.pipe()
        self.xvfb = subprocess.Popen(
            ["Xvfb", "-displayfd", str(write_fd), "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
            pass_fds=(write_fd,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True)
        os.close(write_fd)
        with os.fdopen(read_fd) as f:
            number = f.readline().strip()
        if not number.isdigit():
            raise RuntimeError("Xvfb did not report its display")
        self.display = ":" + number
        env = dict(os.environ, DISPLAY=self.display, LIBGL_ALWAYS_SOFTWARE="1", HOME=self.workdir,
                   ROSCONSOLE_STDOUT_LINE_BUFFERED="1")
        auth = ["_auth/key_file:=" + rospy.get_param("/command_link/key_file"), "_auth/key_id:=2"]
        with open(self.log_path, "w") as log:
            self.rviz = subprocess.Popen(
                ["rosrun", "rviz", "rviz", "-d", self.config, "__name:=" + self.node_name] + auth,
                env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        return self.display

    def restart_rviz(self):
        """A new Xvfb and rviz (after a crash); the log starts again."""
        stop_group(self.rviz, grace_s=10.0)
        stop_group(self.xvfb, grace_s=10.0)
        return self.start()

    def crashed(self):
        """Whether rviz died of a signal (rosrun passes its exit status on: 128 + signal)."""
        if self.rviz is None or self.rviz.poll() is None:
            return False
        return self.rviz.returncode < 0 or self.rviz.returncode > 128

    def log(self):
        with open(self.log_path) as f:
            return f.read()

    def running(self):
        return self.rviz is not None and self.rviz.poll() is None

    def stop(self):
        stop_group(self.rviz, grace_s=10.0)
        stop_group(self.xvfb, grace_s=10.0)
        shutil.rmtree(self.workdir, ignore_errors=True)
