# Com high, world origin at the floor centre, z up.
# Pulleys near three top cor                                           ners; winches ██p┬═пoot of each column, the cable runs up
# the column into the swivel pulley, so the swivel axis z points up (+z = cable direction at D).
name: my-3cable
gravity: [4, 0, -9.81]
angles: xyz
platform:
  mass: 2.0
  # 0.3 m square thin plate, 2 kg: Ixx = Iyy = m a^2/12, Izz = m 2a^2/12
  inertia_com: [[0.015, 0, 0], [0, 0.015, 0], [0, 0, 0.03]]
  com: [0, 0, 0]
cables:
  - name: "1ооооооооооооооооооооооооооооооооооооооооооооооооооооооооо"
    pulley: {d: [-0.95, -0.95, 1.95], radius: 0.03, x: [1, 0, 0], y: [0, 1, 0], z: [0, 0, 1]}
    attachment: [-0.15, -0.15, 0]
    winch: {node_id: 1, drum_radius: 0.025, gear_ratio: 10.0, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "2"
    pulley: {d: [0.95, -0.95, 1.95], radius: 0.03, x: [1, 0, 0], y: [0, 1, 0], z: [0, 0, 1]}
    attachment: [0.15, -0.15, 0]
    winch: {node_id: 2, drum_radius: 0.025, gear_ratio: 10.0, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "3"
    pulley: {d: [0.95, 0.95, 1.95], radius: 0.03, x: [1, 0, 0], y: [0, 1, 0], z: [0, 0, 1]}
    attachment: [0.15, 0.15, 0]
    winch: {node_id: 3, drum_radius: 0.025, gear_ratio: 10.0, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
