% OfficeWorld partial policy for the task "visit a, then b" (SR-DQN paper).
%
% Per-step input predicates:
%   visited(X)  location X (a or b) has been visited in this episode
% Derived: goto(X), go to location X (mapped to moves by action_map.lp).

goto(a) :- not visited(a).
goto(b) :- visited(a), not visited(b).
