format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.011743162048977726
    offset: 67.97275879663788
  thumb.mcp:
    gain: 0.009196616001145628
    offset: 46.64980544747081
  thumb.ip:
    gain: 0.009453929848197543
    offset: 58.355907780979855
  thumb_index.abduction:
    gain: 0.007277504285211968
    offset: 68.90995089543617
  index.mcp:
    gain: 0.010895605258611486
    offset: 74.84935145151327
  index.pip:
    gain: 0.0109121997358927
    offset: 64.13462973530577
  index.dip:
    gain: 0.01112065872360998
    offset: 53.55725600463627
  middle.mcp:
    gain: 0.011578177681011537
    offset: 61.89783733580999
  middle.pip:
    gain: 0.010709939046789603
    offset: 56.87490779711024
  middle.dip:
    gain: 0.010908887714806937
    offset: 52.35092494152669
  middle_index.abduction:
    gain: 0.005668225559312459
    offset: 121.6771356783919
  ring.mcp:
    gain: 0.010769525282662212
    offset: 69.21649484536083
  ring.pip:
    gain: 0.011313818969703451
    offset: 53.09273697168651
  ring.dip:
    gain: 0.00988310794017017
    offset: 46.29505381268604
  ring_middle.abduction:
    gain: 0.0042687619476022304
    offset: 140.82278481012656
  little.mcp:
    gain: 0.010772399308456596
    offset: 71.22243998040177
  little.pip:
    gain: 0.010647401471567928
    offset: 58.96338584367085
  little.dip:
    gain: 0.009600222798236385
    offset: 55.35415091207556
  little_ring.abduction:
    gain: 0.006625158163644707
    offset: 109.81321184510246
  palm.arch:
    gain: 0.008220161196214274
    offset: 50.431831480397946
  wrist.flexion:
    gain: 0.01107277029936836
    offset: 131.55323450134767
  wrist.abduction:
    gain: 0.006362210660648694
    offset: 111.39181286549709
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.0009176876892028861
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
  rms_residual_deg: 2.4804976257860574
  source_recording: <synthetic s07 calibration>
  subject: s07
