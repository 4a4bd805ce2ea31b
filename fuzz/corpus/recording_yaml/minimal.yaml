format: handkin-recording/1
side: right
protocol: free
