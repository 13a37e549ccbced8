format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.010027975090508632
    offset: 50.77560008908713
  thumb.mcp:
    gain: 0.00990764762106798
    offset: 62.5570221752904
  thumb.ip:
    gain: 0.010615058133635991
    offset: 43.25273522975928
  thumb_index.abduction:
    gain: 0.0071431664422784555
    offset: 38.0078969834946
  index.mcp:
    gain: 0.011699822836725864
    offset: 62.6133413622374
  index.pip:
    gain: 0.01022294358277866
    offset: 58.06487218415326
  index.dip:
    gain: 0.009424042425750782
    offset: 64.60953929539296
  middle.mcp:
    gain: 0.00982626232166765
    offset: 32.95241038318911
  middle.pip:
    gain: 0.009102980290631842
    offset: 55.39528738163401
  middle.dip:
    gain: 0.011765824230335654
    offset: 47.3681462140992
  middle_index.abduction:
    gain: 0.004369610339106841
    offset: 124.0143884892086
  ring.mcp:
    gain: 0.009620024461614828
    offset: 69.05382932166304
  ring.pip:
    gain: 0.00940852435285071
    offset: 33.44601435587456
  ring.dip:
    gain: 0.01195152956767504
    offset: 53.24380629340176
  ring_middle.abduction:
    gain: 0.006536581257839514
    offset: 145.28481012658227
  little.mcp:
    gain: 0.011909894652918933
    offset: 57.850134770889476
  little.pip:
    gain: 0.011817450501897805
    offset: 56.82716988306875
  little.dip:
    gain: 0.010171010660654602
    offset: 40.21367297095452
  little_ring.abduction:
    gain: 0.007881514262778234
    offset: 112.67800729040096
  palm.arch:
    gain: 0.008459892880845877
    offset: 75.39527027027023
  wrist.flexion:
    gain: 0.009142588056104958
    offset: 133.80742459396745
  wrist.abduction:
    gain: 0.005220483313060743
    offset: 116.76691729323309
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.001067581196700737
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
  rms_residual_deg: 2.5633598346875464
  source_recording: <synthetic demo02 calibration>
  subject: demo02
