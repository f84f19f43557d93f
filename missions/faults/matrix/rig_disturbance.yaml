# Recoverable: a knock on the rig (0.01 N m s about the pivot) every 25 s
# from t = 15 s.
faults:
  - {type: rig_disturbance, start_s: 15, repeat_every_s: 25, impulse_n_m_s: 0.01}
expect: docked
