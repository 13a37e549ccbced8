format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.010223430677882906
    offset: 66.35388527541079
  thumb.mcp:
    gain: 0.010078548747573052
    offset: 73.14307400379508
  thumb.ip:
    gain: 0.01141392775528913
    offset: 44.672373081463995
  thumb_index.abduction:
    gain: 0.007514137679819034
    offset: 46.04545454545451
  index.mcp:
    gain: 0.009739408700331548
    offset: 48.23461581106554
  index.pip:
    gain: 0.00902494841098717
    offset: 45.365540736445325
  index.dip:
    gain: 0.011022159330648519
    offset: 35.654730317760176
  middle.mcp:
    gain: 0.01047077799625518
    offset: 38.330712413628824
  middle.pip:
    gain: 0.011683237412806483
    offset: 63.41586482046471
  middle.dip:
    gain: 0.010243292922864732
    offset: 71.34535747355146
  middle_index.abduction:
    gain: 0.004432104372368331
    offset: 125.28018867924527
  ring.mcp:
    gain: 0.012270997921038597
    offset: 43.31809242871189
  ring.pip:
    gain: 0.012154528432380183
    offset: 47.39334733551506
  ring.dip:
    gain: 0.012122068177204742
    offset: 39.21722994131428
  ring_middle.abduction:
    gain: 0.004662041641149596
    offset: 125.88759689922485
  little.mcp:
    gain: 0.010092763107417092
    offset: 41.972292191435805
  little.pip:
    gain: 0.012064131745870624
    offset: 70.0867792661619
  little.dip:
    gain: 0.011669260146674501
    offset: 70.98465380249712
  little_ring.abduction:
    gain: 0.005804532336161034
    offset: 107.35277419354834
  palm.arch:
    gain: 0.010282990815890165
    offset: 73.7027027027027
  wrist.flexion:
    gain: 0.010448756054068047
    offset: 129.72222222222217
  wrist.abduction:
    gain: 0.00707155525913686
    offset: 119.07975460122704
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.0023240709634770925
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
  rms_residual_deg: 2.522028155649744
  source_recording: <synthetic s05 calibration>
  subject: s05
