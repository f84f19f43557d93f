# The camera delivers no frames for 3 s while the rig is being centred: the
# centring loses the marker and the mission has to find it again.
# dock6d run missions/dock.yaml --faults missions/faults/camera_blackout.yaml --out out/blackout
faults:
  - {type: camera_blackout, start_s: 6, duration_s: 3}
