% OfficeWorld DeliverCoffee, the paper's partial policy as printed (SR-DQN, §5.1, rules 4-5;
% learned by ISA, Furelos-Blanco et al. 2021). Unchanged: X is a variable, bound by coffee/1
% and office/1, so both rules are safe as printed.
%
% Per-step input predicates (the OfficeWorld feature map):
%   coffee(X)          X is the nearest coffee      office(X)  X is the office
%   hasCoffee          the agent carries coffee
%   hittingDecoration  the move being considered enters a decoration. The paper reads it as
%                      "a decoration in the agent's moving direction"; it has no move
%                      argument, so the advisor evaluates these rules once per candidate move
%                      D with hittingDecoration true exactly when moving D enters a
%                      decoration, and suggests D when that evaluation derives do(D).
% Derived: goto(X), go to location X (mapped to moves by action_map.lp).

goto(X) :- coffee(X), not hasCoffee, not hittingDecoration.
goto(X) :- office(X), hasCoffee, not hittingDecoration.
