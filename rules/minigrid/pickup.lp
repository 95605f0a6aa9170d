% MiniGrid's pickup tasks ("pick up the {c} box|ball": UnlockPickup, BlockedUnlockPickup,
% ObstructedMaze-1Dl/1Dlh/1Dlhb): the key of the locked door, the door, then the target.
% A sub-goal order, the last one first; where it says nothing, the agent explores.
target_in_view :- wanted(X), box(X).
target_in_view :- wanted(X), ball(X).
% 4. The wanted object in view, hands free: pick it up (never toggle it: a box would vanish).
pickup(X) :- wanted(X), box(X), notcarrying.
pickup(X) :- wanted(X), ball(X), notcarrying.
% 3. The wanted object in view, anything else in hand: drop it where MiniGrid lets us.
drop      :- target_in_view, carrying(Y), not wanted(Y).
do(drop)  :- drop, front_empty.
% 2. A locked door in view, its key in hand: open it.
open(D)   :- door(D), locked(D), carrying(K), samecolor(K,D).
% 1b. A ball in front with a locked door straight behind it blocks the way: take it away,
%     then put it down anywhere but in front of a door again.
pickup(B) :- ball(B), front(B), not wanted(B), door(D), locked(D), straight(D), notcarrying.
drop      :- carrying(B), ball(B), not wanted(B), not target_in_view, not door_ahead.
door_ahead :- door(D), straight(D).
% 1a. Hands free, the target not in view: the key of a door seen locked, or a box that may
%     hold it (toggling a box that holds a key leaves the key).
pickup(K) :- key(K), color(K,C), seen_locked(D), color(D,C), notcarrying, not target_in_view.
open(B)   :- box(B), not wanted(B), notcarrying, not key_in_view, not target_in_view.
key_in_view :- key(K).
