format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.010971054147253119
    offset: 38.13954356786493
  thumb.mcp:
    gain: 0.010786504212975926
    offset: 73.04673998428906
  thumb.ip:
    gain: 0.009569835545445651
    offset: 48.60745401742495
  thumb_index.abduction:
    gain: 0.006825000104182709
    offset: 53.604821235102925
  index.mcp:
    gain: 0.010763755306695271
    offset: 71.82954963799239
  index.pip:
    gain: 0.009944439077575768
    offset: 67.25801416736701
  index.dip:
    gain: 0.011018415122776404
    offset: 41.14887863504666
  middle.mcp:
    gain: 0.010380047362408688
    offset: 57.25537792406253
  middle.pip:
    gain: 0.011717567135717593
    offset: 43.11472167278892
  middle.dip:
    gain: 0.011759229934457681
    offset: 64.23409985498238
  middle_index.abduction:
    gain: 0.006273447418649147
    offset: 141.04477611940302
  ring.mcp:
    gain: 0.011476656243958716
    offset: 68.3394867766431
  ring.pip:
    gain: 0.010897317298391626
    offset: 54.597769057801685
  ring.dip:
    gain: 0.011193561906231548
    offset: 63.91841748012152
  ring_middle.abduction:
    gain: 0.0070833654939064785
    offset: 114.82203389830504
  little.mcp:
    gain: 0.011540057968494041
    offset: 65.07937030694242
  little.pip:
    gain: 0.012114193093889123
    offset: 52.437665782493355
  little.dip:
    gain: 0.011086432269820458
    offset: 72.50456381864433
  little_ring.abduction:
    gain: 0.006079360915749724
    offset: 132.29454545454544
  palm.arch:
    gain: 0.007090767864643181
    offset: 66.1545643153527
  wrist.flexion:
    gain: 0.010660672163963783
    offset: 138.3462532299742
  wrist.abduction:
    gain: 0.006803318241409623
    offset: 133.83647798742138
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.0011903465365977238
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
  rms_residual_deg: 2.6491880812377704
  source_recording: <synthetic s03 calibration>
  subject: s03
