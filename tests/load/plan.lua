-- wrk script: POST /api/plan with the built-in planner, cycling through a few prompts.
local prompts = {
  "a person picks up the small box with both hands and carries it to the left",
  "a person walks forward 2 meters and sits on the chair",
  "a person walks to the table and pushes it forward",
  "a person kicks the ball",
}
local i = 0
request = function()
  i = i % #prompts + 1
  local body = '{"text":"' .. prompts[i] .. '","planner":"builtin"}'
  return wrk.format("POST", "/api/plan", { ["Content-Type"] = "application/json" }, body)
end
