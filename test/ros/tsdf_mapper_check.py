#!/usr/bin/python3
"""Checker of tsdf_mapper_node.test: relays frames_to_relay disparity frames of stereo_depth to
the mapper, then one malformed frame, then nothing. The mesh must arrive on /map/mesh (one
TRIANGLE_LIST per block, the pillar's face in it), nothing must be sent once the map stops
changing, ~save_map must write a PLY whose body matches its header and an OctoMap .bt, and
the node must refuse to start (exit code 1) on a bad parameter."""
import os
import subprocess
import unittest

import roslib.packages
import rospy
import rostest
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

PKG = "surface_teleop"


class DisparityRelay(object):
    """Relays stereo_depth's disparity to the mapper as serialized bytes (Debian's ROS has no
    Python stereo_msgs in our package set): frames_to_relay frames, one malformed, then none."""

    def __init__(self, frames_to_relay):
        self.frames_to_relay = frames_to_relay
        self.relayed = 0
        self.publisher = None
        rospy.Subscriber("/stereo/disparity", rospy.AnyMsg, self.on_disparity, queue_size=2)

    def on_disparity(self, msg):
        if self.publisher is None:
            # A raw message class of the publisher's type, from its connection header.
            header = msg._connection_header
            raw = type("RawDisparity", (rospy.AnyMsg,),
                       {"_type": header["type"], "_md5sum": header["md5sum"],
                        "_full_text": header["message_definition"]})
            self.raw = raw
            self.publisher = rospy.Publisher("/tsdf_mapper_test/disparity", raw, queue_size=2)
            rospy.sleep(1.0)  # the mapper connects
        out = self.raw()
        out._buff = msg._buff
        if self.relayed == self.frames_to_relay:
            # Malformed: the image's encoding (a length-prefixed string) says mono8; it must be
            # refused, not integrated.
            out._buff = msg._buff.replace(b"\x05\x00\x00\x0032FC1", b"\x05\x00\x00\x00mono8", 1)
        if self.relayed <= self.frames_to_relay:
            self.publisher.publish(out)
        self.relayed += 1


class TsdfMapperTest(unittest.TestCase):
    def on_mesh(self, msg):
        self.meshes.append((rospy.get_time(), msg))

    def wait_for(self, condition, timeout_s, what):
        deadline = rospy.get_time() + timeout_s
        while not rospy.is_shutdown() and not condition():
            self.assertLess(rospy.get_time(), deadline, "timed out waiting for " + what)
            rospy.sleep(0.1)

    def test_mesh_arrives_only_changes_travel_and_save_map_writes_files(self):
        self.meshes = []  # (receive time, MarkerArray)
        rospy.Subscriber("/map/mesh", MarkerArray, self.on_mesh, queue_size=20)
        relay = DisparityRelay(rospy.get_param("~frames_to_relay", 6))
        self.wait_for(lambda: relay.relayed > relay.frames_to_relay + 1, 120.0,
                      "%d disparity frames" % (relay.frames_to_relay + 2))
        # One mesh period after the last frame the map is meshed; after that nothing changes.
        rospy.sleep(2.5)
        settled = len(self.meshes)
        self.assertGreater(settled, 0, "no /map/mesh message")
        rospy.sleep(3.0)
        self.assertEqual(len(self.meshes), settled,
                         "/map/mesh sent again though no frame was integrated")

        ids = set()
        pillar_face_points = 0
        for _, array in self.meshes:
            in_message = [m.id for m in array.markers]
            self.assertEqual(len(in_message), len(set(in_message)), "a block twice in one update")
            for m in array.markers:
                self.assertEqual(m.header.frame_id, "map")
                self.assertEqual(m.type, Marker.TRIANGLE_LIST)
                if m.action == Marker.ADD:
                    self.assertGreater(len(m.points), 0)
                    self.assertEqual(len(m.points) % 3, 0)
                    ids.add(m.id)
                    # The pillar's (guard's) face towards the vehicle: x = -0.52 m, |y| < 0.5 m.
                    pillar_face_points += sum(
                        1 for p in m.points if abs(p.x + 0.52) < 0.05 and abs(p.y) < 0.45 and p.z > 0.1)
        self.assertGreater(len(ids), 20, "too few blocks meshed")
        self.assertGreater(pillar_face_points, 300, "the pillar's face is not in the mesh")

        rospy.wait_for_service("/tsdf_mapper/save_map", 10.0)
        result = rospy.ServiceProxy("/tsdf_mapper/save_map", Trigger)()
        self.assertTrue(result.success, result.message)
        ply, bt = result.message.split()
        with open(ply, "rb") as f:
            data = f.read()
        header_end = data.index(b"end_header\n") + len(b"end_header\n")
        header = data[:header_end].decode().splitlines()
        self.assertEqual(header[0], "ply")
        self.assertIn("format binary_little_endian 1.0", header)
        vertices = int([l for l in header if l.startswith("element vertex")][0].split()[2])
        faces = int([l for l in header if l.startswith("element face")][0].split()[2])
        self.assertGreater(faces, 1000)
        self.assertEqual(vertices, 3 * faces)
        self.assertEqual(len(data) - header_end, 12 * vertices + 13 * faces)
        with open(bt, "rb") as f:
            self.assertTrue(f.readline().startswith(b"# Octomap OcTree binary file"))
            rest = f.read()
        self.assertIn(b"id OcTree", rest)
        self.assertIn(b"res 0.05", rest)
        self.assertGreater(len(rest), 1000)

    def test_bad_parameters_are_refused(self):
        binary = roslib.packages.find_node(PKG, "tsdf_mapper")[0]
        for name, value in (("voxel_size_m", "-0.05"), ("mesh_rate_hz", "0.0"),
                            ("truncation_m", "0.001"), ("tf_timeout_s", "-1.0")):
            try:
                run = subprocess.run([binary, "__name:=tsdf_mapper_bad_" + name,
                                      "_%s:=%s" % (name, value)], stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, timeout=30, env=os.environ.copy())
            except subprocess.TimeoutExpired:
                self.fail("%s:=%s accepted: the node still runs after 30 s" % (name, value))
            self.assertEqual(run.returncode, 1, "%s:=%s: exit code %d" % (name, value, run.returncode))


if __name__ == "__main__":
    rospy.init_node("tsdf_mapper_check")
    rostest.rosrun(PKG, "tsdf_mapper_node", TsdfMapperTest)
