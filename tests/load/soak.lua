-- wrk script for the soak: each connection waits 10 ms between requests (moderate load).
delay = function()
  return 10
end
