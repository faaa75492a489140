# The stadium cable camera of ../user_robots' users (../shared/data/user-robots/user-stadium-4cable.yaml)
# with its cables' weight and stiffness (issue 37): 8 mm fibre rope, 0.05 kg/m, EA 2e6 N.
# Stadium cable camera ("spidercam"-like): 100 m x 60 m field, masts at the corners,
# pulleys at 30 m height. World origin at the centre spot on the grass, x along the field, z up.
# Winches at the foot of each mast, cable runs up the mast into the swivel pulley:
# swivel axis z points up (+z = cable direction at D). Pulley x points into the field
# (towards the centre spot), y = z cross x.
# Platform origin P: centre of the carriage's attachment plane (the point the operator flies).
name: stadium-4cable
gravity: [0, 0, -9.81]
angles: xyz
platform:
  # 12 kg carriage (0.6 x 0.6 x 0.15 m box at z = 0) + 6 kg gimbal/camera (0.3 x 0.3 x 0.4 m) 0.5 m below
  mass: 18.0
  # about G: carriage 0.3825 / 0.72, gimbal 0.125 / 0.09, parallel axis 0.333 + 0.667
  inertia_com: [[1.51, 0, 0], [0, 1.51, 0], [0, 0, 0.81]]
  com: [0, 0, -0.1667]
cables:
  - name: "1"
    pulley: {d: [-50, -30, 30], radius: 0.2, x: [0.8574929257125442, 0.5144957554275266, 0], y: [-0.5144957554275266, 0.8574929257125442, 0], z: [0, 0, 1]}
    attachment: [-0.3, -0.3, 0]
    winch: {node_id: 1, drum_radius: 0.15, gear_ratio: 10, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "2"
    pulley: {d: [50, -30, 30], radius: 0.2, x: [-0.8574929257125442, 0.5144957554275266, 0], y: [-0.5144957554275266, -0.8574929257125442, 0], z: [0, 0, 1]}
    attachment: [0.3, -0.3, 0]
    winch: {node_id: 2, drum_radius: 0.15, gear_ratio: 10, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "3"
    pulley: {d: [50, 30, 30], radius: 0.2, x: [-0.8574929257125442, -0.5144957554275266, 0], y: [0.5144957554275266, -0.8574929257125442, 0], z: [0, 0, 1]}
    attachment: [0.3, 0.3, 0]
    winch: {node_id: 3, drum_radius: 0.15, gear_ratio: 10, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "4"
    pulley: {d: [-50, 30, 30], radius: 0.2, x: [0.8574929257125442, -0.5144957554275266, 0], y: [0.5144957554275266, 0.8574929257125442, 0], z: [0, 0, 1]}
    attachment: [-0.3, 0.3, 0]
    winch: {node_id: 4, drum_radius: 0.15, gear_ratio: 10, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
cable: {mass_per_length: 0.05, ea: 2.0e6}
