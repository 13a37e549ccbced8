# Column map for tests/glove/data/lab_session.txt: a third-party CyberGlove-18 export with
# whitespace-separated columns: date, time, a hex flags column, 18 sensors in radians, battery.
delimiter: whitespace
header: false
comment: "%"
time:
  columns: [0, 1]
  format: "%Y-%m-%d %H:%M:%S.%f"
layout: cyberglove18
channels: [3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
units: rad
ignore: [2, 21]
meta:
  subject: lab01
