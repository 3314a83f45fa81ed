#!/usr/bin/python3
"""A node that never obtained the control authority and streams setpoints anyway (50 Hz of sim
time): ~axes, ANGLE + THRUST + YAW_RATE by default. m100_sim must refuse every one of them."""
import rospy
from sensor_msgs.msg import Joy

if __name__ == "__main__":
    rospy.init_node("intruder")
    axes = rospy.get_param("~axes", [0.3, 0.0, 70.0, 0.0, 40.0])
    pub = rospy.Publisher("/dji_sdk/flight_control_setpoint_generic", Joy, queue_size=10)
    rate = rospy.Rate(50.0)
    while not rospy.is_shutdown():
        pub.publish(Joy(axes=axes))
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
