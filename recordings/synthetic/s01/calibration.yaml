format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.010174993667841586
    offset: 38.90247030288141
  thumb.mcp:
    gain: 0.01007173908304497
    offset: 32.25490196078431
  thumb.ip:
    gain: 0.011165921587300126
    offset: 74.29028571428574
  thumb_index.abduction:
    gain: 0.0067855117791839545
    offset: 67.0571815718157
  index.mcp:
    gain: 0.009007633962208234
    offset: 64.23284589426325
  index.pip:
    gain: 0.011985979351444648
    offset: 49.552597308638404
  index.dip:
    gain: 0.010950347594190094
    offset: 37.41680080045243
  middle.mcp:
    gain: 0.010854450251734519
    offset: 69.51584047707786
  middle.pip:
    gain: 0.011024965414000483
    offset: 61.66069295101556
  middle.dip:
    gain: 0.011716085147160082
    offset: 62.174660571740475
  middle_index.abduction:
    gain: 0.004668576188462189
    offset: 108.15384615384612
  ring.mcp:
    gain: 0.01160699545199737
    offset: 54.449298597194385
  ring.pip:
    gain: 0.010381989821586595
    offset: 54.00622712163923
  ring.dip:
    gain: 0.00990902993138466
    offset: 35.34529389166345
  ring_middle.abduction:
    gain: 0.004606331903099615
    offset: 136.67204301075265
  little.mcp:
    gain: 0.009907777950410016
    offset: 40.903345724907076
  little.pip:
    gain: 0.009871835622867337
    offset: 48.54019292604501
  little.dip:
    gain: 0.010101790701146399
    offset: 40.085800958997936
  little_ring.abduction:
    gain: 0.005629627520943573
    offset: 108.92416452442164
  palm.arch:
    gain: 0.006323973844362602
    offset: 73.47577854671282
  wrist.flexion:
    gain: 0.009582081926896335
    offset: 112.9641176470589
  wrist.abduction:
    gain: 0.004793068855383457
    offset: 139.02159827213822
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.0004883911409883685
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
  rms_residual_deg: 2.74259970948591
  source_recording: <synthetic s01 calibration>
  subject: s01
