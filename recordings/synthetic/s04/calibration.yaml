format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.012623701876936835
    offset: 46.3120008658432
  thumb.mcp:
    gain: 0.010266642658790173
    offset: 41.37499999999999
  thumb.ip:
    gain: 0.011323996087125438
    offset: 76.41075514874139
  thumb_index.abduction:
    gain: 0.006977744651227668
    offset: 42.47440178074567
  index.mcp:
    gain: 0.011607597821086257
    offset: 70.32537154989384
  index.pip:
    gain: 0.010089036142804554
    offset: 49.932487741621756
  index.dip:
    gain: 0.009593127437817298
    offset: 52.589527808089976
  middle.mcp:
    gain: 0.010080574021334587
    offset: 37.69354099862573
  middle.pip:
    gain: 0.01209722561932454
    offset: 34.77856549161493
  middle.dip:
    gain: 0.01280277055721622
    offset: 61.92472797734388
  middle_index.abduction:
    gain: 0.00678682878024492
    offset: 113.32089552238803
  ring.mcp:
    gain: 0.011558180977314031
    offset: 63.61197746035908
  ring.pip:
    gain: 0.010193618218721508
    offset: 36.23199018204131
  ring.dip:
    gain: 0.01057077098410917
    offset: 69.29439804440823
  ring_middle.abduction:
    gain: 0.006776843288078398
    offset: 131.72413793103445
  little.mcp:
    gain: 0.00996803353634627
    offset: 50.92476276547675
  little.pip:
    gain: 0.01159004757118009
    offset: 64.46317062956582
  little.dip:
    gain: 0.012220791561052644
    offset: 70.5937183145087
  little_ring.abduction:
    gain: 0.005066924523596074
    offset: 127.30520117762512
  palm.arch:
    gain: 0.0065317802873896755
    offset: 44.719676549865234
  wrist.flexion:
    gain: 0.010681147993505457
    offset: 122.74479166666661
  wrist.abduction:
    gain: 0.007274160636168899
    offset: 136.25161290322578
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.000989762723337853
meta:
  poses:
  - flat
  - fist
  - thumb_in
  - thumb_out
  - spread
  - relaxed
  - wrist_flex
  - wrist_side
  rms_residual_deg: 2.308030068068743
  source_recording: <synthetic s04 calibration>
  subject: s04
