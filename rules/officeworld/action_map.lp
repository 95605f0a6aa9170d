% OfficeWorld action map: goto(X) (from a task policy) to primitive moves do(D),
% D in up | right | down | left.
%
% Per-step input predicates:
%   towards(X,D)   moving in direction D brings the agent closer to X
%   decoration(D)  the cell in direction D is a decoration (entering it ends the episode)

do(D) :- goto(X), towards(X,D), not decoration(D).

#show do/1.
