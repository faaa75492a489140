# A 5-cable camera rig that works (issue 24): the user's rig (tests/data/user_robots/user-5cable-camrig.yaml)
# with the fifth cable, from the middle of the long wall (y = 3), attached to the plate's far edge
# (y = -0.15) instead of its near edge. The user's attachments were a scaled copy of the pulley layout:
# at every level pose the five cable lines then meet in one point and the Jacobian is singular. Here
# they do not, and equilibria exist over much of the room once the held angles e2, e3 are searched
# (`cdpr workspace --search-angles`): with one free coordinate (e1) a 5-cable platform is level only
# where the layout allows it, elsewhere it must be held tilted.
# 4 m x 3 m room, pulleys at 3.0 m.
# Winches on the floor, cable runs up a column into each pulley: swivel axis z points up.
# Pulley x points into the room (towards the centre), y = z cross x.
name: camrig-5cable
gravity: [0, 0, -9.81]
angles: xyz
platform:
  mass: 3.5
  # plate 2.0 kg (0.4x0.3x0.05) + camera 1.5 kg hanging below; about G
  inertia_com: [[0.032, 0, 0], [0, 0.044, 0], [0, 0, 0.044]]
  com: [0, 0, -0.08]
cables:
  - name: "1"
    pulley: {d: [0, 0, 3.0], radius: 0.04, x: [0.8, 0.6, 0], y: [-0.6, 0.8, 0], z: [0, 0, 1]}
    attachment: [-0.2, -0.15, 0]
    winch: {node_id: 1, drum_radius: 0.03, gear_ratio: 10, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "2"
    pulley: {d: [4, 0, 3.0], radius: 0.04, x: [-0.8, 0.6, 0], y: [-0.6, -0.8, 0], z: [0, 0, 1]}
    attachment: [0.2, -0.15, 0]
    winch: {node_id: 2, drum_radius: 0.03, gear_ratio: 10, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "3"
    pulley: {d: [4, 3, 3.0], radius: 0.04, x: [-0.8, -0.6, 0], y: [0.6, -0.8, 0], z: [0, 0, 1]}
    attachment: [0.2, 0.15, 0]
    winch: {node_id: 3, drum_radius: 0.03, gear_ratio: 10, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "4"
    pulley: {d: [0, 3, 3.0], radius: 0.04, x: [0.8, -0.6, 0], y: [0.6, 0.8, 0], z: [0, 0, 1]}
    attachment: [-0.2, 0.15, 0]
    winch: {node_id: 4, drum_radius: 0.03, gear_ratio: 10, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "5"
    pulley: {d: [2, 3, 3.0], radius: 0.04, x: [0, -1, 0], y: [1, 0, 0], z: [0, 0, 1]}
    attachment: [0, -0.15, 0]
    winch: {node_id: 5, drum_radius: 0.03, gear_ratio: 10, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
sim:
  ea: 1.0e5
