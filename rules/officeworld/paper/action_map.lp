% OfficeWorld action map after the paper's (SR-DQN, §5.1):
%     left :- goto(X), on_left(X).
%     right :- goto(X), on_right(X).
%     forward :- goto(X), straight(X).
% The paper's three relative actions presuppose an agent with a heading (as in MiniGrid).
% OfficeWorld's agent has none: its actions are the four absolute moves up, right, down and
% left. So the map keeps the paper's form, "do the move when the target lies that way", with
% the move as an argument of one body predicate (the "necessary body predicate" the paper adds
% to the features) and do/1 as the head, as the advisor reads actions:
%   towards(X,D)   moving D shortens the shortest (decoration-avoiding) path to X
% Unlike the shipped rules/officeworld/action_map.lp there is no `not decoration(D)`: the
% paper's policy says it, as `not hittingDecoration`.

do(D) :- goto(X), towards(X,D).

#show do/1.
