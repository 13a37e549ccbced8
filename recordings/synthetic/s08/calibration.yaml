format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.011055502195471743
    offset: 76.0225147656122
  thumb.mcp:
    gain: 0.011281489836241726
    offset: 56.34542456718881
  thumb.ip:
    gain: 0.010877766718897439
    offset: 64.82446206115516
  thumb_index.abduction:
    gain: 0.00818245940370107
    offset: 53.21473941368071
  index.mcp:
    gain: 0.012429372561261934
    offset: 45.69228587634713
  index.pip:
    gain: 0.011891028569744508
    offset: 56.85638477495296
  index.dip:
    gain: 0.009259195146745029
    offset: 69.62596599690879
  middle.mcp:
    gain: 0.011751249669418857
    offset: 50.203106252499644
  middle.pip:
    gain: 0.01011620691901728
    offset: 65.63589491775109
  middle.dip:
    gain: 0.012060907942476651
    offset: 59.512830206511985
  middle_index.abduction:
    gain: 0.007661509564429059
    offset: 122.80487804878044
  ring.mcp:
    gain: 0.010938451563792202
    offset: 53.81062670299729
  ring.pip:
    gain: 0.010277449440890577
    offset: 48.717665029104566
  ring.dip:
    gain: 0.009904914896445568
    offset: 52.58733599543639
  ring_middle.abduction:
    gain: 0.0041495023632618895
    offset: 125.71276595744678
  little.mcp:
    gain: 0.010540576528392666
    offset: 55.982481401487874
  little.pip:
    gain: 0.009829895825376264
    offset: 43.91290106160463
  little.dip:
    gain: 0.011417822236406977
    offset: 46.25146599986723
  little_ring.abduction:
    gain: 0.00645635889598619
    offset: 125.08936685852771
  palm.arch:
    gain: 0.006972585225374637
    offset: 41.419889502762416
  wrist.flexion:
    gain: 0.010887174038963724
    offset: 127.10170603674538
  wrist.abduction:
    gain: 0.006813437329574641
    offset: 139.7210031347963
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.001079848898857266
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
  rms_residual_deg: 2.44302013494439
  source_recording: <synthetic s08 calibration>
  subject: s08
