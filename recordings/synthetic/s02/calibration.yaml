format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.012114328593949519
    offset: 44.83663849876781
  thumb.mcp:
    gain: 0.009670919988171298
    offset: 70.44691186675921
  thumb.ip:
    gain: 0.011909328547529541
    offset: 71.76296296296292
  thumb_index.abduction:
    gain: 0.006043607266594215
    offset: 43.74213536701622
  index.mcp:
    gain: 0.01086785674526754
    offset: 34.9181141439206
  index.pip:
    gain: 0.011920278804367438
    offset: 41.66716253179136
  index.dip:
    gain: 0.008992986885180245
    offset: 45.51915846172677
  middle.mcp:
    gain: 0.009717275691668739
    offset: 42.30349248452694
  middle.pip:
    gain: 0.00967100275273254
    offset: 51.420628431258024
  middle.dip:
    gain: 0.009032515105370061
    offset: 44.86152214358993
  middle_index.abduction:
    gain: 0.004322985413975142
    offset: 119.28169014084506
  ring.mcp:
    gain: 0.01088019707955724
    offset: 68.4431594488189
  ring.pip:
    gain: 0.010559313563132224
    offset: 47.10762711864405
  ring.dip:
    gain: 0.011005501225135099
    offset: 43.25366543770895
  ring_middle.abduction:
    gain: 0.0038672998839951434
    offset: 120.97391304347823
  little.mcp:
    gain: 0.011990535126818662
    offset: 65.23564954682782
  little.pip:
    gain: 0.011971934273821183
    offset: 66.27376977790681
  little.dip:
    gain: 0.012315883221343912
    offset: 37.83863625586799
  little_ring.abduction:
    gain: 0.005863702525500786
    offset: 124.57638500279798
  palm.arch:
    gain: 0.00670393066093592
    offset: 72.85564053537283
  wrist.flexion:
    gain: 0.010723311930709377
    offset: 114.66797900262469
  wrist.abduction:
    gain: 0.005129876609673303
    offset: 115.74429223744296
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.0012739011961173411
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
  rms_residual_deg: 2.513831545746073
  source_recording: <synthetic s02 calibration>
  subject: s02
