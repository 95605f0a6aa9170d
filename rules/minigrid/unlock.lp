% Unlock ("open the door"): first the key of the wanted door's colour, then the door.
% The key, wherever it lies in view, when the hands are free; the door need not be in view.
pickup(K) :- key(K), color(K,C), wanted(D), color(D,C), notcarrying.
% The wanted door, locked, in view, with its key in hand: open it.
open(D)   :- wanted(D), door(D), locked(D), carrying(K), samecolor(K,D).
