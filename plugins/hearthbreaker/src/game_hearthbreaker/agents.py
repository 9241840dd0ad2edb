"""The agents that play the decks: a greedy Trade agent and a random agent.

:class:`TradeAgent`, in the spirit of Hearthbreaker's ``TradeAgent`` (the reference's
player): each turn it

1. plays cards greedily: of the cards it can play now, the set that spends the most mana
   (The Coin when it makes a larger set affordable), the most expensive card of that set
   first, recomputing after each card (cards may draw cards); a card is only played when it
   does something (a targeted spell needs a target the agent wants, an area spell needs
   enemies, a heal needs damage; a secret when it may go up: no copy of it up, fewer than
   5), at what each card costs now (cost auras and discounts); a Choose One card plays its
   first useful option;
2. uses its hero power when 2 mana are left;
3. attacks: with lethal damage on board and no Taunt in the way, everything goes face;
   otherwise each attack is the best trade, valued by the board value (attack + health) of
   the minions killed minus that of the minions lost; when Taunts stand, the best attack on a
   Taunt; when no trade gains value, the attacker goes face.

Targets: a harmful effect picks the most valuable enemy minion it kills (damage), the most
valuable enemy minion it may (destroy, silence, transform, ...), or the enemy hero; a helpful
one picks the friendly minion with the highest attack, a heal the most damaged friend.

:class:`RandomAgent` plays uniformly random legal actions (cards with random targets,
attacks on random legal targets, the hero power) until it draws "end turn"; for tests.
"""

from __future__ import annotations

from .cards import Card
from .engine import (
    BOARD_LIMIT,
    START_HEALTH,
    Game,
    Minion,
    Player,
    attack,
    can_add_secret,
    can_play,
    cost,
    heal_hurts,
    play,
    targets,
    use_power,
)
from .vocabulary import (
    BECOME_COPY,
    BOUNCE,
    BOUNCE_COST,
    DAMAGE,
    DESTROY,
    DIES_AT_END,
    ENEMIES,
    ENEMY_MINIONS,
    FREEZE,
    FRIENDLY_MINIONS,
    HEAL,
    INSTEAD,
    MINION,
    SACRIFICE,
    SET_HERO_HP,
    SPELL,
    STEALTH,
    TAUNT,
    TEMP_ATK,
)

# cards whose only effects hit enemy groups: worth casting only when enemies stand
_AREA = (ENEMY_MINIONS, ENEMIES)


def value(m: Minion) -> int:
    """A minion's board value: attack + health, and a little for its keywords."""
    return m.atk + m.hp + (2 if m.shield else 0) + (1 if m.flags & TAUNT else 0)


def _first_chosen(spec) -> tuple[int, int]:
    for op, sel, a, _b, c in spec.effects:
        if sel == 1:  # CHOSEN
            if op == INSTEAD:  # plan for the effect without the condition (the surer one)
                return c[0][0], c[0][2]
            return op, a
    return -1, 0


def choose_target(g: Game, p: Player, spec, spell: bool):
    """The chosen target the Trade agent wants for ``spec`` (a card or an option), or None."""
    cands = targets(p, spec.target, spec.cond, spell)
    if not cands:
        return None
    op, amount = _first_chosen(spec)
    o = p.opp
    if op == SET_HERO_HP:  # lower the enemy hero's health, else raise its own
        return o if o.hp > amount else (p if p.hp < amount else None)
    if any(e[0] == DIES_AT_END for e in spec.effects):  # a last attack: the cheapest ready one
        ready = [t for t in cands if t.__class__ is Minion and t.owner is p and t.can_attack()]
        return min(ready, key=value) if ready else None
    if op == SACRIFICE:  # the friend whose attack kills the most enemy value, for the least
        n_bonus = p.spell_power()
        best, best_gain = None, 0
        for t in cands:
            if t.__class__ is not Minion or t.owner is not p:
                continue
            n = t.atk + n_bonus
            gain = sum(value(e) for e in o.board if not e.shield and e.hp <= n) - value(t)
            if gain > best_gain:
                best, best_gain = t, gain
        return best
    if op == HEAL and heal_hurts(p):  # healing hurts: a heal is a damage
        kills = [t for t in cands if t.__class__ is Minion and t.owner is o and not t.shield
                 and t.hp <= amount]
        if kills:
            return max(kills, key=value)
        return o if o in cands else None
    if op == BECOME_COPY:
        return max((t for t in cands if t.__class__ is Minion), key=value, default=None)
    if spec.hostile:
        enemies = [t for t in cands if t.__class__ is Minion and t.owner is o]
        if op == DAMAGE:
            n = amount + (p.spell_power() if spell else 0)
            kills = [t for t in enemies if not t.shield and t.hp <= n]
            if kills:
                return max(kills, key=value)
            if o in cands:
                return o
            return max(enemies, key=value) if enemies else None
        if op == FREEZE:
            if enemies:
                return max(enemies, key=lambda t: t.atk)
            return o if o in cands else None
        if enemies:
            return max(enemies, key=value)
        return o if o in cands and op not in (DESTROY,) else None
    friends = [t for t in cands if t is p or (t.__class__ is Minion and t.owner is p)]
    if op == HEAL:
        hurt = [t for t in friends if t.hp < (START_HEALTH if t is p else t.max_hp)]
        if not hurt:
            return None
        return max(hurt, key=lambda t: (START_HEALTH if t is p else t.max_hp) - t.hp)
    minions = [t for t in friends if t is not p]
    if not minions or op == BOUNCE or op == BOUNCE_COST:  # its own minion back: never wanted
        return None
    if op == TEMP_ATK:
        ready = [t for t in minions if t.can_attack()]
        return max(ready, key=lambda t: t.atk) if ready else None
    return max(minions, key=lambda t: (t.atk, t.hp))


def _useful(g: Game, p: Player, card: Card):
    """(useful, option, target) for playing ``card`` now (a secret: when it may go up)."""
    if card.secret is not None:
        return can_add_secret(p, card), 0, None
    specs = card.choices or (card,)
    spell = card.kind == SPELL
    for i, spec in enumerate(specs):
        if spec.target:
            t = choose_target(g, p, spec, spell)
            if t is None and (spell or spec is not card):
                if spec.needs_target or spell:
                    continue
            return True, i, t
        if spell and spec.effects and all(e[1] in _AREA for e in spec.effects) \
                and not p.opp.board:
            continue
        if spell and spec.effects and all(e[1] == FRIENDLY_MINIONS for e in spec.effects) \
                and not p.board:
            continue
        if spell and spec.effects and all(e[0] == HEAL for e in spec.effects) \
                and p.hp >= START_HEALTH:
            continue
        return True, i, None
    return False, 0, None


def _best_spend(costs: list[int], mana: int) -> tuple[int, tuple[int, ...]]:
    """The largest total cost of a subset of ``costs`` within ``mana``, and that subset."""
    best: dict[int, tuple[int, ...]] = {0: ()}
    for i, c in enumerate(costs):
        if c > mana:
            continue
        for s, sub in list(best.items()):
            t = s + c
            if t <= mana and t not in best:
                best[t] = (*sub, i)
    top = max(best)
    return top, best[top]


class TradeAgent:
    """Greedy: spend the most mana, trade for board value, take lethal."""

    name = "trade"

    def __init__(self, rng=None):
        self.rng = rng

    def take_turn(self, g: Game, p: Player) -> None:
        """Play cards, the hero power, then attacks."""
        self.play_cards(g, p)
        if g.over:
            return
        if not p.power_used and p.mana >= 2:
            self.hero_power(g, p)
            if g.over:
                return
        self.attacks(g, p)

    def play_cards(self, g: Game, p: Player) -> None:
        """Spend the most mana, most expensive card first."""
        for _ in range(20):
            cands = []
            coin = None
            for card in p.hand:
                k = cost(p, card) if g.costs or card.self_cost else card.cost
                if k > p.mana + 1 or (card.kind == MINION and len(p.board) >= BOARD_LIMIT):
                    continue
                if card.id == "GAME_005":
                    coin = card
                    continue
                ok, option, target = _useful(g, p, card)
                if ok:
                    cands.append((card, option, target, k))
            if not cands:
                return
            costs = [c[3] for c in cands]
            spent, subset = _best_spend(costs, p.mana)
            if coin is not None:
                with_coin, _ = _best_spend(costs, p.mana + 1)
                if with_coin > spent:
                    play(g, p, coin)
                    continue
            if not subset:
                free = [c for c in cands if c[3] == 0]
                if not free:
                    return
                card, option, target, _ = free[0]
            else:
                card, option, target, _ = max((cands[i] for i in subset), key=lambda c: c[3])
            play(g, p, card, target, option)
            if g.over:
                return

    def hero_power(self, g: Game, p: Player) -> None:
        """Use the hero power when it does something."""
        power = p.power
        target = None
        if power.target:
            target = choose_target(g, p, power, True)
            if target is None:
                return
        if p.cls in ("paladin", "shaman") and len(p.board) >= BOARD_LIMIT:
            return
        use_power(g, p, target)

    def attacks(self, g: Game, p: Player) -> None:
        """Lethal, else the best trades, else face."""
        o = p.opp
        for _ in range(30):
            attackers = [m for m in p.board if m.can_attack()]
            hero = p.hero_can_attack()
            if not attackers and not hero:
                return
            taunts = [m for m in o.board if m.flags & TAUNT and not m.flags & STEALTH]
            if not taunts:
                total = sum(m.atk * (m.attacks if m.attacks > 0 else 0) for m in attackers)
                if hero:
                    total += p.attack
                if total >= o.hp + o.armor:
                    a = attackers[0] if attackers else p
                    attack(g, p, a, o)
                    if g.over:
                        return
                    continue
            pool = taunts or [m for m in o.board if not m.flags & STEALTH]
            best, best_score = None, None
            for a in attackers:
                for t in pool:
                    kills = a.atk >= t.hp and not t.shield
                    dies = t.atk >= a.hp and not a.shield
                    score = (value(t) if kills else 0) - (value(a) if dies else 0)
                    if not kills and taunts:
                        score = min(a.atk, t.hp) - (value(a) if dies else 0) - 100
                    if best_score is None or score > best_score:
                        best, best_score = (a, t), score
            if taunts:
                if best is None:
                    if hero and p.hp > max(t.atk for t in taunts):
                        attack(g, p, p, min(taunts, key=lambda t: t.hp))
                        continue
                    return
                attack(g, p, *best)
                continue
            if best is not None and best_score > 0:
                attack(g, p, *best)
                continue
            if attackers:
                attack(g, p, attackers[0], o)
            else:
                attack(g, p, p, o)
            if g.over:
                return


class RandomAgent:
    """Uniformly random legal actions until it picks "end turn"."""

    name = "random"

    def __init__(self, rng=None):
        self.rng = rng

    def take_turn(self, g: Game, p: Player) -> None:
        """Random actions, then end the turn."""
        rng = self.rng or g.rng
        for _ in range(40):
            actions: list = [None]
            for card in p.hand:
                if not can_play(p, card):
                    continue
                specs = card.choices or (card,)
                for i, spec in enumerate(specs):
                    if spec.target:
                        ts = targets(p, spec.target, spec.cond, card.kind == SPELL)
                        if ts:
                            actions.extend(("play", card, t, i) for t in ts)
                        elif card.kind != SPELL:
                            actions.append(("play", card, None, i))
                    else:
                        actions.append(("play", card, None, i))
            o = p.opp
            taunts = [m for m in o.board if m.flags & TAUNT and not m.flags & STEALTH]
            pool = taunts or [*[m for m in o.board if not m.flags & STEALTH], o]
            for a in [m for m in p.board if m.can_attack()] + ([p] if p.hero_can_attack()
                                                             else []):
                actions.extend(("attack", a, t) for t in pool)
            if not p.power_used and p.mana >= 2:
                ts = targets(p, p.power.target, None, True) if p.power.target else [None]
                actions.extend(("power", t) for t in ts)
            act = actions[rng.randrange(len(actions))]
            if act is None:
                return
            if act[0] == "play":
                play(g, p, act[1], act[2], act[3])
            elif act[0] == "attack":
                attack(g, p, act[1], act[2])
            else:
                use_power(g, p, act[1])
            if g.over:
                return


AGENTS = {"trade": TradeAgent, "random": RandomAgent}
