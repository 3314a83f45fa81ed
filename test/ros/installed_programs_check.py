#!/usr/bin/python3
"""Every program the project starts is installed by scripts/apt-packages.txt.

A fresh machine has only what the list installs (apt-get --no-install-recommends): a program
that a developer's machine happens to have from earlier installs (rosrun once) fails there. This
check finds the external programs that scripts/, .ci/, launch/ and test/ start (as a shell
command word, as the first element of a Python subprocess argument list, or as a launch file's
<node pkg=...>) and fails unless each is on this machine and provided by a listed package or by
a package the listed ones depend on (or an essential package, which every Debian system has).
"""
import os
import re
import subprocess
import sys
import unittest

import rospkg

# Programs the project is known to call; a new one must be added here to be checked (the
# shell and Python patterns below also find any other word of this list).
PROGRAMS = ["rosrun", "roslaunch", "rostopic", "rosservice", "rosparam", "rosnode", "rosbag",
            "rostest", "rospack", "catkin_make", "catkin_test_results", "Xvfb", "import",
            "convert", "xdotool", "ip", "socat", "clang-format", "dpkg-deb", "apt-get", "timeout",
            "setsid", "tee"]
SOURCE_DIRS = ["scripts", ".ci", "launch", "test"]


def package_root():
    return rospkg.RosPack().get_path("surface_teleop")


def listed_packages(root):
    with open(os.path.join(root, "scripts", "apt-packages.txt")) as f:
        return {line.split("#")[0].strip() for line in f if line.split("#")[0].strip()}


def installed_closure(roots):
    """The listed packages, what they depend on (recursively, alternatives included), and the
    essential / required packages."""
    out = subprocess.run(["dpkg-query", "-W", "-f",
                          "${Package}\t${Essential}\t${Priority}\t${Pre-Depends}, ${Depends}\t${Provides}\n"],
                         check=True, stdout=subprocess.PIPE, text=True).stdout
    depends, provided_by, closure = {}, {}, set()
    for line in out.splitlines():
        name, essential, priority, deps, provides = (line.split("\t") + [""] * 5)[:5]
        depends[name] = [d.strip().split(" ")[0].split(":")[0]
                         for d in re.split(r"[,|]", deps) if d.strip()]
        for p in provides.split(","):
            if p.strip():
                provided_by.setdefault(p.strip().split(" ")[0], []).append(name)
        if essential == "yes" or priority == "required":
            closure.add(name)
    todo = list(roots) + list(closure)
    while todo:
        name = todo.pop()
        for real in [name] + provided_by.get(name, []):
            if real in depends and real not in closure:
                closure.add(real)
                todo.extend(depends[real])
    return closure


def programs_used(root):
    """program -> first place (file:line) it is started from."""
    words = "|".join(re.escape(p) for p in PROGRAMS)
    shell = re.compile(r"(?:^|[;&|(`]|\$\(|\bthen\b|\bdo\b|\bexec\b|\bsudo\b|\bas_root\b)\s*(%s)(?=\s|$)" % words)
    python = re.compile(r"""\[\s*["'](%s)["']""" % words)
    used = {}
    for folder in SOURCE_DIRS:
        for dirpath, _, files in os.walk(os.path.join(root, folder)):
            for name in files:
                path = os.path.join(dirpath, name)
                if not name.endswith((".sh", ".py", ".launch", ".test")) and "." in name \
                        or path == os.path.abspath(__file__):
                    continue  # data and docs (the package list itself), and this file
                try:
                    with open(path) as f:
                        lines = f.readlines()
                except (UnicodeDecodeError, OSError):
                    continue
                is_python = name.endswith(".py") or (lines and "python" in lines[0])
                for number, line in enumerate(lines, 1):
                    code = line.split("#")[0] if not is_python else line
                    pattern = python if is_python else shell
                    for match in pattern.finditer(code.strip()):
                        used.setdefault(match.group(1), "%s:%d" % (os.path.relpath(path, root), number))
    return used


def launch_node_packages(root):
    """ROS packages other than ours whose nodes the launch files start."""
    found = {}
    for folder in ("launch", "test"):
        for dirpath, _, files in os.walk(os.path.join(root, folder)):
            for name in files:
                if not name.endswith((".launch", ".test")):
                    continue
                with open(os.path.join(dirpath, name)) as f:
                    for number, line in enumerate(f, 1):
                        for pkg, node_type in re.findall(r'<node[^>]*pkg="([^"]+)"[^>]*type="([^"]+)"', line):
                            if pkg != "surface_teleop":
                                found.setdefault((pkg, node_type), "%s:%d" % (os.path.join(folder, name), number))
    return found


class InstalledPrograms(unittest.TestCase):
    def setUp(self):
        self.root = package_root()
        self.closure = installed_closure(listed_packages(self.root))

    def owner(self, path):
        """The Debian package that installed path (merged /usr: dpkg may know it as /bin/...)."""
        real = os.path.realpath(path)
        candidates = [real, path]
        for usr, bare in (("/usr/bin/", "/bin/"), ("/usr/sbin/", "/sbin/")):
            candidates += [c.replace(usr, bare, 1) for c in (real, path) if c.startswith(usr)]
        for candidate in candidates:
            result = subprocess.run(["dpkg", "-S", candidate], stdout=subprocess.PIPE,
                                    stderr=subprocess.DEVNULL, text=True)
            if result.returncode == 0:
                return result.stdout.split(":")[0].split(",")[0].strip()
        return None

    @staticmethod
    def on_path(program):
        """Every copy of program on PATH, first one first."""
        found = []
        for folder in os.environ.get("PATH", "").split(os.pathsep):
            path = os.path.join(folder, program)
            if os.path.isfile(path) and os.access(path, os.X_OK) and path not in found:
                found.append(path)
        return found

    def test_every_program_comes_from_a_listed_package(self):
        used = programs_used(self.root)
        self.assertIn("roslaunch", used, "the scan found nothing: is it reading the sources?")
        problems = []
        for program, where in sorted(used.items()):
            paths = self.on_path(program)
            if not paths:
                problems.append("%s (started at %s) is not installed" % (program, where))
                continue
            # A machine may have its own copies in /usr/local: what counts is that a listed
            # package provides one too, as it will on a fresh machine.
            owners = [o for o in (self.owner(p) for p in paths) if o]
            if not owners:
                problems.append("%s (%s, started at %s) belongs to no Debian package"
                                % (program, ", ".join(paths), where))
            elif not any(o in self.closure for o in owners):
                problems.append("%s (started at %s) comes from '%s', which scripts/apt-packages.txt "
                                "neither lists nor pulls in" % (program, where, "', '".join(owners)))
        self.assertEqual(problems, [], "\n".join(problems))

    def test_every_launched_ros_package_is_installed(self):
        rospack = rospkg.RosPack()
        problems = []
        for (pkg, node_type), where in sorted(launch_node_packages(self.root).items()):
            try:
                path = rospack.get_path(pkg)
            except rospkg.ResourceNotFound:
                problems.append("ROS package %s (node %s at %s) is not installed" % (pkg, node_type, where))
                continue
            owner = self.owner(os.path.join(path, "package.xml"))
            if owner is not None and owner not in self.closure:
                problems.append("ROS package %s (at %s) comes from '%s', which scripts/apt-packages.txt "
                                "neither lists nor pulls in" % (pkg, where, owner))
        self.assertEqual(problems, [], "\n".join(problems))


if __name__ == "__main__":
    import rostest
    rostest.rosrun("surface_teleop", "installed_programs", InstalledPrograms, sys.argv)
