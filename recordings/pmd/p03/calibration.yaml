format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.009442347057818741
    offset: 51.178393254582616
  thumb.mcp:
    gain: 0.010958112221081026
    offset: 41.5632132781056
  thumb.ip:
    gain: 0.010421966982321196
    offset: 44.91924359595233
  thumb_index.abduction:
    gain: 0.006540999439549636
    offset: 72.93452413124939
  index.mcp:
    gain: 0.009407086616296106
    offset: 66.79922769655869
  index.pip:
    gain: 0.012172651707670094
    offset: 61.676591354192645
  index.dip:
    gain: 0.01082561467177845
    offset: 54.581625120322464
  middle.mcp:
    gain: 0.012372973054553524
    offset: 40.38507487607256
  middle.pip:
    gain: 0.009951116809854318
    offset: 64.73495514537149
  middle.dip:
    gain: 0.00958415900318716
    offset: 46.0077644663514
  middle_index.abduction:
    gain: 0.006402054680488898
    offset: 124.788276918469
  ring.mcp:
    gain: 0.009247676769686356
    offset: 36.450808822733414
  ring.pip:
    gain: 0.010705280992228668
    offset: 47.796319530161234
  ring.dip:
    gain: 0.010088538778223738
    offset: 38.48699985314019
  ring_middle.abduction:
    gain: 0.0074250140694438645
    offset: 141.53820330834517
  little.mcp:
    gain: 0.01195443001560861
    offset: 67.32751034031398
  little.pip:
    gain: 0.012214588953378876
    offset: 54.98075655558197
  little.dip:
    gain: 0.011446777439337048
    offset: 46.300501486789415
  little_ring.abduction:
    gain: 0.007311036742717496
    offset: 111.63813894016724
  palm.arch:
    gain: 0.008630863443416244
    offset: 60.29724235684121
  wrist.flexion:
    gain: 0.009784181862494992
    offset: 135.69165608091743
  wrist.abduction:
    gain: 0.006517062858181958
    offset: 129.14683814351918
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.0017772852409516887
meta:
  kind: 'true'
