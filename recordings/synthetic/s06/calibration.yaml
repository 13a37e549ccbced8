format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.01185868721856803
    offset: 43.60763190101986
  thumb.mcp:
    gain: 0.009584788479182172
    offset: 60.51446280991737
  thumb.ip:
    gain: 0.009240445632703806
    offset: 57.12607449856734
  thumb_index.abduction:
    gain: 0.007604679353794417
    offset: 35.2235445724682
  index.mcp:
    gain: 0.012441975397314543
    offset: 50.08684321735457
  index.pip:
    gain: 0.011425388111543507
    offset: 44.346942537210275
  index.dip:
    gain: 0.01304546250498972
    offset: 56.70053070507958
  middle.mcp:
    gain: 0.012086637955675146
    offset: 39.01978691019785
  middle.pip:
    gain: 0.010105185584536987
    offset: 61.60414129110837
  middle.dip:
    gain: 0.010476756300369018
    offset: 42.88327086049542
  middle_index.abduction:
    gain: 0.006777270164320355
    offset: 112.31182795698923
  ring.mcp:
    gain: 0.01199165912640277
    offset: 55.112525527569765
  ring.pip:
    gain: 0.011571222784235401
    offset: 55.67182908056162
  ring.dip:
    gain: 0.01090913215540175
    offset: 55.22631480207615
  ring_middle.abduction:
    gain: 0.006326112499138027
    offset: 114.85714285714282
  little.mcp:
    gain: 0.009262527271901773
    offset: 59.591005067567565
  little.pip:
    gain: 0.011975437461683405
    offset: 75.90596640278044
  little.dip:
    gain: 0.011274350652102652
    offset: 62.53992346111438
  little_ring.abduction:
    gain: 0.006126979883813036
    offset: 123.61706186971935
  palm.arch:
    gain: 0.0064856608038655625
    offset: 50.23779603673273
  wrist.flexion:
    gain: 0.010291867825027987
    offset: 128.53125000000003
  wrist.abduction:
    gain: 0.004746546221542149
    offset: 115.43237250554324
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.0013336222200047675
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
  rms_residual_deg: 2.495704020965841
  source_recording: <synthetic s06 calibration>
  subject: s06
