% DoorKey action map: high-level actions (pickup/1, open/1, goto/1 from policy.lp) to
% MiniGrid primitive actions do(A), A in pickup | toggle | left | right | forward.
%
% Per-step input predicates (besides those of policy.lp), relative to the agent:
%   front(X)     X is in the cell in front of the agent
%   on_left(X)   X is to the agent's left (turn left to face it)
%   on_right(X)  X is to the agent's right (turn right to face it)
%   straight(X)  X is ahead of the agent, not adjacent
%   blocked      the cell in front of the agent cannot be entered

do(pickup)  :- pickup(X), front(X).
goto(X)     :- pickup(X), not front(X).
do(toggle)  :- open(X), front(X).
goto(X)     :- open(X), not front(X).
do(left)    :- goto(X), on_left(X).
do(right)   :- goto(X), on_right(X).
do(forward) :- goto(X), straight(X), not blocked.
do(forward) :- goto(X), goal(X), front(X).

#show do/1.
