% DoorKey partial policy (SR-DQN paper, learned on DoorKey 5x5 with one key).
%
% Per-step input predicates, from the agent's view; objects are named by colour and kind,
% e.g. key_red, door_yellow, goal:
%   door(X)          X is a door in view          key(X)       X is a key in view
%   goal(X)          X is the goal                locked(X)    door X is locked
%   unlocked         the door is unlocked          samecolor(X,Y) X and Y have the same colour
%   carrying(X)      the agent carries X             (given in both directions)
%   notcarrying      the agent carries nothing
% Derived high-level actions:
%   pickup(X)  pick up key X          open(X)  open door X          goto(X)  go to X

pickup(X) :- key(X), samecolor(X,Y), door(Y), notcarrying.
open(X)   :- key(Z), samecolor(X,Z), door(X), locked(X), carrying(Z).
goto(X)   :- goal(X), unlocked.
