% KeyCorridor ("pick up the {c} ball"): its sub-goals 1 to 4, the last one first.
% 4. The wanted ball in view and the hands free: pick it up.
pickup(X) :- wanted(X), ball(X), notcarrying.
% 3. The wanted ball in view and a key in hand (the door is open behind it): drop the key.
drop      :- wanted(X), ball(X), carrying(K), key(K).
do(drop)  :- drop, front_empty.
% 2. A locked door in view and its key in hand: open it.
open(D)   :- door(D), locked(D), carrying(K), samecolor(K,D).
% 1. No ball in view, hands free: the key of a door seen locked, when it is in view.
pickup(K) :- key(K), color(K,C), seen_locked(D), color(D,C), notcarrying, not ball_in_view.
ball_in_view :- wanted(X), ball(X).
