format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.011142432523370884
    offset: 60.319658007110945
  thumb.mcp:
    gain: 0.009987716107976649
    offset: 50.21589688506981
  thumb.ip:
    gain: 0.010378500277676962
    offset: 58.331125827814546
  thumb_index.abduction:
    gain: 0.005915360225138907
    offset: 47.36492502343017
  index.mcp:
    gain: 0.011135512546842785
    offset: 72.69887955182078
  index.pip:
    gain: 0.00941204082289956
    offset: 69.83270996259772
  index.dip:
    gain: 0.010652352620648063
    offset: 53.43191202322064
  middle.mcp:
    gain: 0.01096438815359447
    offset: 48.11252495009983
  middle.pip:
    gain: 0.01154086234421721
    offset: 52.854869658819695
  middle.dip:
    gain: 0.010994449366473515
    offset: 62.986329048622174
  middle_index.abduction:
    gain: 0.006102881522509382
    offset: 123.4753886010362
  ring.mcp:
    gain: 0.009959870467790469
    offset: 53.65503080082132
  ring.pip:
    gain: 0.01118489393663633
    offset: 53.04267061515681
  ring.dip:
    gain: 0.00951422098092392
    offset: 54.800436442989636
  ring_middle.abduction:
    gain: 0.005585053606381853
    offset: 134.49999999999994
  little.mcp:
    gain: 0.011150521940448755
    offset: 61.852888888888906
  little.pip:
    gain: 0.009518826851245525
    offset: 70.80875945883975
  little.dip:
    gain: 0.009151117395594826
    offset: 40.0088655626086
  little_ring.abduction:
    gain: 0.007120875507199741
    offset: 145.15923783599862
  palm.arch:
    gain: 0.008630267636618548
    offset: 39.62436548223349
  wrist.flexion:
    gain: 0.009019948691806586
    offset: 137.36275626423685
  wrist.abduction:
    gain: 0.006677267273106008
    offset: 117.59040590405901
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.0012271081930843569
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
  rms_residual_deg: 2.7060988217274864
  source_recording: <synthetic demo03 calibration>
  subject: demo03
