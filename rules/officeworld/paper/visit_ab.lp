% OfficeWorld VisitAB, the paper's partial policy (SR-DQN, §5.1, rules 6-7), as printed but for
% case. The paper writes
%     goto(A) :- visited(NONE).
%     goto(B) :- visited(A).
% In ASP (and clingo) an uppercase name is a variable: as printed both rules are unsafe (A and
% B occur in no positive body atom) and clingo refuses them, and `visited(NONE)` would match
% any visited fact. The evident meaning is the rooms a and b and the marker "no room visited",
% so the three names are written as constants; nothing else changes.
%
% Per-step input predicates (the OfficeWorld feature map):
%   visited(X)     room X (a, b, c or d) is flagged as visited in this episode (the
%                  observation's room flags; for PatrolAB a room counts only in order)
%   visited(none)  no room is flagged yet
% Derived: goto(X), go to location X (mapped to moves by action_map.lp).

goto(a) :- visited(none).
goto(b) :- visited(a).
