format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.010851730176687698
    offset: 62.01151383063943
  thumb.mcp:
    gain: 0.011669158819617402
    offset: 56.47062290970707
  thumb.ip:
    gain: 0.011578101936874271
    offset: 55.00774456571588
  thumb_index.abduction:
    gain: 0.006816852723177816
    offset: 43.20080500856186
  index.mcp:
    gain: 0.01205336810759228
    offset: 39.469211615756585
  index.pip:
    gain: 0.010913255966290336
    offset: 67.31804125888675
  index.dip:
    gain: 0.012352794906389339
    offset: 45.192915373827816
  middle.mcp:
    gain: 0.010120552115030849
    offset: 53.489624228294026
  middle.pip:
    gain: 0.010977773028432425
    offset: 67.76095980897594
  middle.dip:
    gain: 0.00952110477514801
    offset: 35.62528116060099
  middle_index.abduction:
    gain: 0.007508112750100099
    offset: 113.41924846346882
  ring.mcp:
    gain: 0.010991906381811911
    offset: 48.51545014404302
  ring.pip:
    gain: 0.011590313272531079
    offset: 62.843495276184996
  ring.dip:
    gain: 0.009637475957695872
    offset: 41.06109738017014
  ring_middle.abduction:
    gain: 0.0070063283485431
    offset: 129.7190346157338
  little.mcp:
    gain: 0.011650468556793993
    offset: 53.38809330452678
  little.pip:
    gain: 0.010268541556351795
    offset: 64.6470097460491
  little.dip:
    gain: 0.009590240721423218
    offset: 56.598508688119594
  little_ring.abduction:
    gain: 0.007827892476671275
    offset: 113.26547818425011
  palm.arch:
    gain: 0.009926929146514418
    offset: 57.82973771437291
  wrist.flexion:
    gain: 0.009611669536578044
    offset: 142.71533431159523
  wrist.abduction:
    gain: 0.007368123134482813
    offset: 123.13413425939893
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.0009710042590495157
meta:
  kind: 'true'
