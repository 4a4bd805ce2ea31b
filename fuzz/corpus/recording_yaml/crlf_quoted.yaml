format: handkin-recording/1
side: left
protocol: "tapping"
subject: 's 02'
description: |
  two lines
  of text
phases: []
