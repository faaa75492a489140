# Invalid on purpose: the simulated drives' rated torque (0x6076) negative.
name: unibo-4cable
gravity: [0, 0, -9.81]
angles: xyz
platform:
  mass: 8.0
  inertia_com: [[0.1338, 0.0059, 0.0021], [0.0059, 0.1814, -0.0055], [0.0021, -0.0055, 0.2602]]
  com: [0.002, -0.002, 0.200]
cables:
  - name: "1"
    pulley: {d: [0.219, -1.316, 0.527], radius: 0.025, x: [0, 1, 0], y: [0, 0, -1], z: [-1, 0, 0]}
    attachment: [-0.144, -0.219, 0.264]
    winch: {node_id: 1, drum_radius: 0.02, gear_ratio: 1.0, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "2"
    pulley: {d: [2.295, -1.158, 0.521], radius: 0.025, x: [-1, 0, 0], y: [0, 0, -1], z: [0, -1, 0]}
    attachment: [0.115, -0.233, 0.270]
    winch: {node_id: 2, drum_radius: 0.02, gear_ratio: 1.0, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "3"
    pulley: {d: [2.153, 0.973, 0.560], radius: 0.025, x: [0, -1, 0], y: [0, 0, -1], z: [1, 0, 0]}
    attachment: [0.142, 0.220, 0.266]
    winch: {node_id: 3, drum_radius: 0.02, gear_ratio: 1.0, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "4"
    pulley: {d: [0.0532, 0.796, 0.532], radius: 0.025, x: [1, 0, 0], y: [0, 0, -1], z: [0, 1, 0]}
    attachment: [-0.120, 0.236, 0.266]
    winch: {node_id: 4, drum_radius: 0.02, gear_ratio: 1.0, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
sim: {drives: {rated_torque: -2.0}}
