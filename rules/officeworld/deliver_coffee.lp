% OfficeWorld partial policy for the task "deliver coffee to the office" (SR-DQN paper).
%
% Per-step input predicates:
%   coffee(X)   X is a coffee location       office(X)  X is the office
%   mail(X)     X is a mail location         room(X)    X is a room
%   hasCoffee   the agent carries coffee     hasMail    the agent carries mail
% Derived: goto(X), go to location X (mapped to moves by action_map.lp).

goto(X) :- coffee(X), not hasCoffee.
goto(X) :- office(X), hasCoffee.
