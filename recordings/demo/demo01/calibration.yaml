format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.0091615956159437
    offset: 43.365523040634095
  thumb.mcp:
    gain: 0.010519009148035743
    offset: 64.33383685800601
  thumb.ip:
    gain: 0.011137700479099392
    offset: 74.12072892938497
  thumb_index.abduction:
    gain: 0.007428234555217085
    offset: 37.758235294117654
  index.mcp:
    gain: 0.011791122101062779
    offset: 66.02216418909872
  index.pip:
    gain: 0.009796757136271731
    offset: 59.68655072007557
  index.dip:
    gain: 0.01227388360710794
    offset: 62.03590059755287
  middle.mcp:
    gain: 0.01183384853492808
    offset: 61.59564865957159
  middle.pip:
    gain: 0.011937482860905284
    offset: 66.20277096262086
  middle.dip:
    gain: 0.011707077246631904
    offset: 73.53719537286817
  middle_index.abduction:
    gain: 0.0061664137257402525
    offset: 143.4240506329114
  ring.mcp:
    gain: 0.010823376961120557
    offset: 70.32736635605693
  ring.pip:
    gain: 0.010442140823897704
    offset: 66.79464285714286
  ring.dip:
    gain: 0.011639704774606834
    offset: 44.69335306781484
  ring_middle.abduction:
    gain: 0.003688978592981251
    offset: 128.91260162601634
  little.mcp:
    gain: 0.011863055165748475
    offset: 71.39557606188087
  little.pip:
    gain: 0.010681423475097297
    offset: 68.30149240892868
  little.dip:
    gain: 0.010952514231190284
    offset: 71.42022967074875
  little_ring.abduction:
    gain: 0.006430998940656761
    offset: 111.80472165549402
  palm.arch:
    gain: 0.006806809410440807
    offset: 53.826976744186005
  wrist.flexion:
    gain: 0.008860527862286412
    offset: 137.6016483516484
  wrist.abduction:
    gain: 0.0063172691780939575
    offset: 115.09302325581396
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.0011391287037217273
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
  rms_residual_deg: 2.521085818757581
  source_recording: <synthetic demo01 calibration>
  subject: demo01
