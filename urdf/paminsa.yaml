# PAMINSA loop closures (Gepetto example-parallel-robots convention).
# Each pair of frames must coincide in position (type 3d). Closures 1-9: per leg k,
# joint 4 (3k-2) and the joint-3 hinge as two points on its axis (3k-1, 3k);
# 10, 11: P5 of legs 2 and 3 on the platform. Motors: M1, M2, M3, M4.
closed_loop:
- [closedloop1_A, closedloop1_B]
- [closedloop2_A, closedloop2_B]
- [closedloop3_A, closedloop3_B]
- [closedloop4_A, closedloop4_B]
- [closedloop5_A, closedloop5_B]
- [closedloop6_A, closedloop6_B]
- [closedloop7_A, closedloop7_B]
- [closedloop8_A, closedloop8_B]
- [closedloop9_A, closedloop9_B]
- [closedloop10_A, closedloop10_B]
- [closedloop11_A, closedloop11_B]
type: [3d, 3d, 3d, 3d, 3d, 3d, 3d, 3d, 3d, 3d, 3d]
name_mot: [leg1_joint10, leg2_joint10, leg3_joint10, joint1]
joint_name: []
joint_type: []
