name: studies
studies:
  - name: speed
    scene: ../small_2d.yaml
    sweep:
      parameters:
        impactor.velocity: {from: 5 m/s, to: 10 m/s, steps: 2}
    errors:
      contact_half_width: {against: hertz_line_contact}
  - name: size
    scene: ../small_2d.yaml
    sweep:
      parameters:
        mesh.impact_zone.element_size: {values: [0.5 mm, 0.25 mm]}
    errors:
      peak_force: {against: finest, finest: smallest}
