format: graspsim-calibration 1
model: angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]
channels:
  thumb.rotation:
    gain: 0.012391708687561898
    offset: 50.080322298345294
  thumb.mcp:
    gain: 0.01063550456727949
    offset: 64.90007088099864
  thumb.ip:
    gain: 0.009979149503652538
    offset: 54.301841722117516
  thumb_index.abduction:
    gain: 0.006009539634017893
    offset: 61.83944096909646
  index.mcp:
    gain: 0.011319357394288554
    offset: 46.815543935234516
  index.pip:
    gain: 0.00978187048828594
    offset: 56.06745765482469
  index.dip:
    gain: 0.010090937143855293
    offset: 41.43979697985892
  middle.mcp:
    gain: 0.01003822640171994
    offset: 60.14492247440455
  middle.pip:
    gain: 0.011641663306642914
    offset: 73.02587116759594
  middle.dip:
    gain: 0.012122585438364848
    offset: 48.47923254647917
  middle_index.abduction:
    gain: 0.005968829034804926
    offset: 141.1877243189827
  ring.mcp:
    gain: 0.011799913960425823
    offset: 64.18488743566385
  ring.pip:
    gain: 0.009309075636728364
    offset: 61.04544532558798
  ring.dip:
    gain: 0.010480299076607365
    offset: 59.62678036163587
  ring_middle.abduction:
    gain: 0.006225906193154084
    offset: 112.04715229095976
  little.mcp:
    gain: 0.010674372762082995
    offset: 69.27442981765245
  little.pip:
    gain: 0.010489063072449482
    offset: 40.35677638334342
  little.dip:
    gain: 0.010656904202006616
    offset: 64.49178702302441
  little_ring.abduction:
    gain: 0.007864405561814114
    offset: 110.23484787527588
  palm.arch:
    gain: 0.008309258109350022
    offset: 40.762810278182855
  wrist.flexion:
    gain: 0.010220618752391908
    offset: 137.70378727337436
  wrist.abduction:
    gain: 0.0067817170143243885
    offset: 134.81223369650692
cross_coupling:
- target: thumb.rotation
  source: thumb_index.abduction
  gain: -0.0008696505667170775
meta:
  kind: 'true'
