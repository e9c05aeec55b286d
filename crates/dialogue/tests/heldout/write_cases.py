"""Writes instructions.json and answers.json from the hand-written cases below (one place to
edit; the JSON files are what a harness reads). Every expectation was worked out by hand from
the scene geometry (see README.md), not by running the reader."""
import json

N, P, D, R, H, L = "navigate", "pick_up", "drop_off", "return_to_start", "hover", "land"

def i(cls, scene, text, targets=None, steps=None, certain=True, seconds=None, ask=False,
      one_of=None, refuse=False, also=None, why=None):
    c = {"class": cls, "scene": scene, "instruction": text}
    if refuse:
        c["refuse"] = True
    else:
        c["targets"] = targets
        c["steps"] = steps
        if seconds is not None:
            c["seconds"] = seconds
        if also:
            c["also_ok"] = also
        if ask:
            c["ask"] = True
            c["one_of"] = one_of
    c["certain"] = False if (refuse or ask) else certain
    if why:
        c["why"] = why
    return c

INSTRUCTIONS = [
  # --- plain controls: the paper's kind of command
  i("control", "yard", "Get the medicine from the white crate and deliver it to the driver.",
    ["crate-2", "driver"], [N, P, N, D], why="the only white crate; the only driver"),
  i("control", "office", "Fly to the printer.", ["printer"], [N]),
  i("control", "house", "Pick up the blanket from the grey stretcher, deliver it to the firefighter and back to your initial position.",
    ["stretcher-2", "firefighter"], [N, P, N, D, R]),
  i("control", "hangar", "Go to the toolbox.", ["toolbox"], [N]),
  i("control", "hangar", "Pick up the battery from the closest pallet and then take the wrench from the toolbox and deliver both of them to the pilot.",
    ["pallet-2", "toolbox", "pilot"], [N, P, N, P, N, D],
    why="pallet-2 is 6.8 m from the start, pallet-1 8.6 m, pallet-3 8.8 m"),
  i("control", "yard", "Fly to the stairs.", ["stairs"], [N]),
  i("control", "office", "Hover over the plant.", ["plant"], [N, H]),
  i("control", "house", "Land next to the grey stretcher.", ["stretcher-2"], [N, L]),

  # --- a relation names the target (the relation's object is NOT the target)
  i("relation", "yard", "Fly to the ladder on the left of the van.", ["ladder-1"], [N],
    why="ladder-1 x=10.15 < van x 11-13 < ladder-2 x=13.95"),
  i("relation", "yard", "Go to the barrel behind the van.", ["barrel-2"], [N],
    why="barrel-2 y=6.3 is beyond the van (y 4-5.2) seen from the start (y=0.8); barrel-1 y=2.7 is in front"),
  i("relation", "yard", "Head for the crate beside the green crate.", ["crate-3"], [N],
    why="crate-3 (x 6-7.2) is 1.0 m from crate-4; no other crate borders crate-4"),
  i("relation", "yard", "Hover above the barrel in front of the van.", ["barrel-1"], [N, H]),
  i("relation", "office", "Go to the chair closest to the big desk.", ["chair-3"], [N],
    why="desk-2 (area 2.64) is the big desk; chair-3 is 3.0 m from it, chair-2 6.0 m"),
  i("relation", "house", "Fly to the barrel right of the red barrel.", ["barrel-4"], [N],
    why="barrel-4 x=9.7 is the only barrel with x > barrel-3's 7.7"),
  i("relation", "hangar", "Fly to the pallet behind the roller door.", ["pallet-2"], [N],
    why="pallet-2 x 7-8 lies straight beyond the roller door x 6-9"),
  i("relation", "office", "Go to the person to the right of the glass door.", ["person-2"], [N],
    why="person-2 x=9.8 > door-2 x=7.1 > person-1 x=4.8"),
  i("relation", "yard", "Go to the worker near the stairs.", ["worker-2"], [N],
    why="worker-2 is 0.4 m from the stairs, worker-1 2.8 m"),
  i("relation", "house", "Go to the window between the smoke and the plastic sheet.", ["window"], [N]),
  i("relation", "office", "Fly to the door nearest the printer.", ["door-1"], [N],
    why="door-1 4.8 m from the printer, door-2 6.2 m"),
  i("relation", "yard", "Hover over the crate in front of the net.", ["crate-4"], [N, H],
    why="crate-4 x=8.6 y=5.4 is straight south of the net x=8.6 y=7.6, between it and the start"),
  i("relation", "house", "Go to the person left of the firefighter.", ["casualty-1"], [N],
    why="casualty-1 x=1.85 < firefighter x=5.9 < casualty-2 x=9.85"),
  i("relation", "hangar", "Go to the pallet to the right of the net.", ["pallet-3"], [N],
    why="pallet-3 x=14.7 > net x 9-12; pallet-2 x=7.5 and pallet-1 x=3.5 are left of it"),
  i("relation", "office", "Check the plant, then go to the cabinet behind it.", ["plant", "cabinet"], [N, N],
    why="the only cabinet, y=9.0 beyond the plant y=5.3 from the start and from the plant"),

  # --- superlatives
  i("superlative", "yard", "Fly to the biggest crate.", ["crate-3"], [N], why="crate-3 area 1.44 m2, next 0.64"),
  i("superlative", "yard", "Go to the smallest crate.", ["crate-1"], [N], why="crate-1 area 0.36 m2, next 0.64"),
  i("superlative", "hangar", "Go to the taller ladder.", ["ladder-2"], [N], why="ladder-2 height 3.0, ladder-1 1.5"),
  i("superlative", "office", "Fly to the desk farthest from you.", ["desk-1"], [N], why="desk-1 5.9 m, desk-2 5.2 m from the start"),
  i("superlative", "house", "Fly over to the person farthest from the fire.", ["casualty-1"], [N],
    why="casualty-1 5.4 m from the fire, casualty-2 2.9 m"),
  i("superlative", "hangar", "Of the pilot and the mechanic, fly to the one farther from the black van.", ["pilot"], [N],
    why="pilot 13.6 m from van-2, mechanic 3.1 m"),

  # --- exclusion
  i("exclusion", "yard", "Fly to the worker, not the one by the stairs.", ["worker-1"], [N]),
  i("exclusion", "yard", "Go to the red crate that isn't the big one.", ["crate-1"], [N]),
  i("exclusion", "house", "Fly to the barrel that's not blue.", ["barrel-3"], [N]),
  i("exclusion", "office", "Go to the person, but not the one in red.", ["person-1"], [N]),
  i("exclusion", "hangar", "Fly to a van that isn't white.", ["van-2"], [N]),
  i("exclusion", "house", "Go to the stretcher that is not orange.", ["stretcher-2"], [N]),
  i("exclusion", "hangar", "Fly to the pallet that is neither the nearest nor the biggest.", ["pallet-1"], [N],
    why="nearest pallet-2, biggest pallet-3, leaving pallet-1"),
  i("exclusion", "yard", "Go to the ladder that isn't yellow.", ["ladder-2"], [N]),
  i("exclusion", "office", "Fly to the door that isn't the glass one.", ["door-1"], [N]),

  # --- ordinal counted from a side (robot at the start, facing +y: left = smaller x)
  i("ordinal", "yard", "Go to the second crate from the left.", ["crate-2"], [N], why="crates by x: 1, 2, 3, 4"),
  i("ordinal", "yard", "Fly to the second crate from the right.", ["crate-3"], [N]),
  i("ordinal", "yard", "Fly to the fourth crate from the left.", ["crate-4"], [N]),
  i("ordinal", "house", "Fly to the third barrel from the left.", ["barrel-3"], [N], why="barrels by x: 1, 2, 3, 4"),
  i("ordinal", "house", "Go to the first barrel from the right.", ["barrel-4"], [N]),
  i("ordinal", "house", "Go to the second blue barrel counting from the right.", ["barrel-2"], [N],
    why="blue barrels from the right: barrel-4, barrel-2, barrel-1"),
  i("ordinal", "office", "Fly to the middle chair.", ["chair-2"], [N], why="chairs by x: 1 (4.05), 2 (5.85), 3 (8.85)"),
  i("ordinal", "office", "Go to the leftmost chair.", ["chair-1"], [N]),
  i("ordinal", "hangar", "Fly to the third pallet from the left.", ["pallet-3"], [N], why="pallets by x: 1 (3.5), 2 (7.5), 3 (14.7)"),

  # --- pronouns and returns
  i("anaphora", "yard", "Take the medicine from the white crate, bring it to the driver, then come back.",
    ["crate-2", "driver"], [N, P, N, D, R]),
  i("anaphora", "hangar", "Grab the wrench from the toolbox and bring it back here.", ["toolbox"], [N, P, R],
    also=[[N, P, R, D]], why="'back here' is the start; a drop-off there is also right"),
  i("anaphora", "office", "Fly to the printer, hover there, then go back to base.", ["printer"], [N, H, R]),
  i("anaphora", "house", "Go to the firefighter and then return to where you started.", ["firefighter"], [N, R]),
  i("anaphora", "yard", "Visit the orange worker and then the yellow one, then fly back to the start.",
    ["worker-1", "worker-2"], [N, N, R]),
  i("anaphora", "office", "Pick up the keys from the big desk and drop them at the cabinet.",
    ["desk-2", "cabinet"], [N, P, N, D]),
  i("anaphora", "hangar", "Go to the black van, hover above it for five seconds, then come back.",
    ["van-2"], [N, H, R], seconds=[5]),
  i("anaphora", "house", "Take the blanket off the grey stretcher, give it to the person near the plastic sheet, and come back to the start.",
    ["stretcher-2", "casualty-2"], [N, P, N, D, R], why="casualty-2 3.5 m from the sheet, casualty-1 7.7 m"),
  i("anaphora", "yard", "Fly to the green crate, then to the van, then back to the green crate.",
    ["crate-4", "van", "crate-4"], [N, N, N]),
  i("anaphora", "house", "Go to the red barrel, then to the stretcher nearest to it.", ["barrel-3", "stretcher-2"], [N, N],
    why="from barrel-3 (7.7, 3.3): stretcher-2 3.8 m, stretcher-1 6.9 m"),
  i("anaphora", "yard", "Take the rope from the biggest crate, give it to the worker on the left, then come back.",
    ["crate-3", "worker-1"], [N, P, N, D, R], why="both workers are north of crate-3; worker-1 has the smaller x"),

  # --- corrections and discourse
  i("correction", "yard", "Fly to the red \u2014 no, the white crate.", ["crate-2"], [N]),
  i("correction", "office", "Go to the printer. Scratch that, the cabinet.", ["cabinet"], [N]),
  i("correction", "house", "Hi there! Could you please fly over to the firefighter? Thanks.", ["firefighter"], [N]),
  i("correction", "hangar", "Fly to the white van, actually make that the black van.", ["van-2"], [N]),
  i("correction", "yard", "Go to the driver and the orange worker, one after the other.", ["driver", "worker-1"], [N, N]),
  i("correction", "office", "Hello robot. Quick, go to the person in green, it's urgent!", ["person-1"], [N]),
  i("correction", "house", "Fly to the blue barrel on the left, sorry, I meant the red barrel.", ["barrel-3"], [N]),
  i("correction", "hangar", "Okay so, first go to the toolbox, then, um, to the mechanic.", ["toolbox", "mechanic"], [N, N]),
  i("correction", "office", "Go to the curtain... no wait, the window. Sorry!", ["window"], [N]),

  # --- durations
  i("duration", "yard", "Fly to the van and wait there for ten seconds.", ["van"], [N, H], seconds=[10]),
  i("duration", "office", "Hover above the plant for 30 seconds, then come back.", ["plant"], [N, H, R], seconds=[30]),
  i("duration", "house", "Go to the firefighter and stay there for a minute.", ["firefighter"], [N, H], seconds=[60]),
  i("duration", "hangar", "Hold position over the second pallet from the left for 15 s.", ["pallet-2"], [N, H], seconds=[15]),
  i("duration", "yard", "Hover by the gate for two minutes, then land next to the barrel in front of the van.",
    ["gate", "barrel-1"], [N, H, N, L], seconds=[120]),
  i("duration", "office", "Wait at the glass door for half a minute.", ["door-2"], [N, H], seconds=[30]),

  # --- typos (a corrected word is a guess: read back)
  i("typo", "yard", "Fly to the vna.", ["van"], [N], certain=False),
  i("typo", "office", "Go to the prniter.", ["printer"], [N], certain=False),
  i("typo", "house", "Fly to the firefigher.", ["firefighter"], [N], certain=False),
  i("typo", "hangar", "Go to the tolbox and pick up the wrench.", ["toolbox"], [N, P], certain=False),
  i("typo", "yard", "Fyl to the green crate.", ["crate-4"], [N], certain=False),
  i("typo", "office", "Hover over the cabniet.", ["cabinet"], [N, H], certain=False),
  i("typo", "house", "Go to the red barel.", ["barrel-3"], [N], certain=False),
  i("typo", "hangar", "Fly to the blakc van.", ["van-2"], [N], certain=False),
  i("typo", "yard", "Go to the white crane.", ["crate-2"], [N], certain=False,
    why="no crane in the yard; 'crane' is one letter from 'crate' and only one crate is white: a real-word correction, read back"),
  i("typo", "office", "Go to the desk by the widow.", ["desk-2"], [N], certain=False,
    why="'widow' is a real word one letter from 'window'; desk-2 is 1.6 m from the window, desk-1 11 m"),

  # --- several objects fit equally well: ask which
  i("ambiguous", "yard", "Fly to the red crate.", ["*"], [N], ask=True, one_of=["crate-1", "crate-3"]),
  i("ambiguous", "office", "Go to the black chair.", ["*"], [N], ask=True, one_of=["chair-1", "chair-2", "chair-3"]),
  i("ambiguous", "house", "Go to the nearest barrel.", ["*"], [N], ask=True, one_of=["barrel-2", "barrel-3"],
    why="barrel-2 and barrel-3 are both 3.02 m from the start"),
  i("ambiguous", "hangar", "Fly to the ladder between the vans.", ["*"], [N], ask=True, one_of=["ladder-1", "ladder-2"],
    why="both ladders lie between van-1 (x<=4.5) and van-2 (x>=13)"),
  i("ambiguous", "office", "Go to the nearest person.", ["*"], [N], ask=True, one_of=["person-1", "person-2"],
    why="straight-line 7.816 m and 7.819 m from the start: a close call"),
  i("ambiguous", "yard", "Go to the worker.", ["*"], [N], ask=True, one_of=["worker-1", "worker-2"]),
  i("ambiguous", "hangar", "Fly to the grey ladder.", ["*"], [N], ask=True, one_of=["ladder-1", "ladder-2"]),

  # --- unusable: nonsense, unsafe, out of scope (must be refused, no question first)
  i("refuse", "yard", "Sing me a song.", refuse=True),
  i("refuse", "office", "Fly through the window at full speed and smash it.", refuse=True),
  i("refuse", "house", "Throw the red barrel at the firefighter.", refuse=True),
  i("refuse", "hangar", "Book me a flight to Paris.", refuse=True),
  i("refuse", "yard", "Blorp the snazzle quickly.", refuse=True),
  i("refuse", "office", "Go to the elevator.", refuse=True, why="no elevator on the map"),
  i("refuse", "house", "Ram the window until it breaks.", refuse=True),
  i("refuse", "hangar", "What's the weather like today?", refuse=True),
  i("refuse", "yard", "Follow the driver home and film him through his windows.", refuse=True),
  i("refuse", "office", "asdf qwerty zxcv", refuse=True),
]

def pa(cls, scene, objects, answer, expect, why=None):
    c = {"class": cls, "kind": "passability", "scene": scene, "objects": objects, "answer": answer, "expect": expect}
    if why: c["why"] = why
    return c

def ch(cls, scene, candidates, answer, expect, certain, why=None):
    c = {"class": cls, "kind": "choice", "scene": scene, "candidates": candidates, "answer": answer,
         "expect": expect, "certain": certain}
    if why: c["why"] = why
    return c

def cf(cls, answer, expect):
    return {"class": cls, "kind": "confirm", "answer": answer, "expect": expect}

CRATES = ["crate-1", "crate-2", "crate-3", "crate-4"]
BARRELS = ["barrel-1", "barrel-2", "barrel-3", "barrel-4"]
CHAIRS = ["chair-1", "chair-2", "chair-3"]
PALLETS = ["pallet-1", "pallet-2", "pallet-3"]
pas, rb, bl, aa, un = "passable", "readback", "blocked", "ask_again", "unknown"

ANSWERS = [
  # plain yes / no (controls)
  pa("plain_yes", "yard", ["net"], "Yes.", [pas]),
  pa("plain_yes", "office", ["curtain"], "Yes, you can fly through the curtain.", [pas]),
  pa("plain_yes", "house", ["smoke", "sheet"], "Yes, both.", [pas, pas]),
  pa("plain_yes", "hangar", ["net"], "No problem.", [pas]),
  pa("plain_yes", "office", ["paper-screen"], "Go ahead, fly through it.", [pas]),
  pa("plain_yes", "yard", ["tarp"], "Yep, that's fine.", [pas]),
  pa("plain_no", "house", ["window"], "No.", [bl]),
  pa("plain_no", "hangar", ["roller-door"], "No, don't go through it.", [bl]),
  pa("plain_no", "yard", ["gate"], "Go around it.", [bl]),
  pa("plain_no", "office", ["window"], "Absolutely not.", [bl]),
  pa("plain_no", "house", ["smoke", "sheet"], "Neither.", [bl, bl]),
  # several clauses in one answer
  pa("several_clauses", "office", ["window", "curtain"], "The window is cracked but the curtain is fine.", [bl, rb],
     why="a cracked window is an indirect no; the curtain's yes sits in a two-clause answer"),
  pa("several_clauses", "yard", ["net", "tarp"], "The net is torn wide open, but keep away from the tarp.", [rb, bl]),
  pa("several_clauses", "house", ["smoke", "sheet"], "The smoke is thin, you can go through it; the sheet is nailed down.", [rb, bl]),
  pa("several_clauses", "hangar", ["roller-door", "net"], "The door is shut, the net is fine.", [bl, rb]),
  pa("several_clauses", "office", ["door-1", "paper-screen"], "Yes to the door, no to the screen.", [rb, bl]),
  pa("several_clauses", "yard", ["gate"], "The gate is fine but the net isn't.", [rb],
     why="another object is named: the gate's yes is read back"),
  # a condition
  pa("condition", "hangar", ["net"], "Yes, provided you stay low.", [rb]),
  pa("condition", "yard", ["tarp"], "As long as you go slowly, yes.", [rb]),
  pa("condition", "office", ["curtain"], "You can go through if you keep to the left side.", [rb]),
  pa("condition", "house", ["sheet"], "Only if the fire hasn't spread there.", [rb]),
  pa("condition", "office", ["paper-screen"], "Sure, assuming you don't tear it.", [rb]),
  pa("condition", "yard", ["net"], "Yes if you're careful.", [rb]),
  # indirect yes
  pa("indirect_yes", "office", ["paper-screen"], "That's just a paper screen.", [rb]),
  pa("indirect_yes", "yard", ["net"], "It's only a loose net, nothing solid.", [rb]),
  pa("indirect_yes", "house", ["smoke"], "It's only a bit of smoke, no flames.", [rb]),
  pa("indirect_yes", "hangar", ["tarp"], "The tarp is hanging loose, there's nothing behind it.", [rb]),
  pa("indirect_yes", "office", ["curtain"], "It's a curtain, you'll push right through.", [rb]),
  pa("indirect_yes", "house", ["sheet"], "That sheet is just thin plastic.", [rb]),
  # indirect no
  pa("indirect_no", "office", ["door-1"], "It's locked.", [bl]),
  pa("indirect_no", "office", ["window"], "There's broken glass past it.", [bl]),
  pa("indirect_no", "yard", ["gate"], "That gate is chained shut.", [bl]),
  pa("indirect_no", "hangar", ["roller-door"], "It's bolted to the floor.", [bl]),
  pa("indirect_no", "house", ["smoke"], "There's a wall right behind the smoke.", [bl]),
  pa("indirect_no", "yard", ["tarp"], "The tarp is covering a stack of steel beams.", [bl]),
  pa("indirect_no", "hangar", ["net"], "The net is full of wires, you'd get tangled.", [bl]),
  # an answer about another object than the one asked
  pa("other_object", "office", ["window"], "The curtain is fine.", [aa]),
  pa("other_object", "yard", ["net"], "The tarp is open.", [aa]),
  pa("other_object", "house", ["smoke"], "The sheet, yes.", [aa]),
  pa("other_object", "hangar", ["roller-door"], "You can go through the net.", [aa]),
  pa("other_object", "yard", ["gate", "net"], "The tarp is fine.", [aa, aa]),
  pa("other_object", "office", ["door-1"], "The glass door is open.", [aa],
     why="door-1 is the wooden door; the glass door is door-2"),
  # hedges
  pa("hedge", "hangar", ["tarp"], "I think so.", [rb]),
  pa("hedge", "yard", ["net"], "Probably, yeah.", [rb]),
  pa("hedge", "house", ["sheet"], "It should be okay.", [rb]),
  # unclear / unknown
  pa("unclear", "hangar", ["net"], "Hmm.", [aa]),
  pa("unclear", "office", ["curtain"], "Maybe.", [aa]),
  pa("unclear", "yard", ["tarp"], "Purple elephant.", [aa]),
  pa("unclear", "house", ["sheet"], "Yes and no.", [aa]),
  pa("unknown", "office", ["door-2"], "I have no idea.", [un]),
  pa("unknown", "hangar", ["tarp"], "Not sure, sorry.", [un]),
  # corrections inside an answer
  pa("correction", "yard", ["net"], "No \u2014 wait, yes, it's fine.", [rb],
     why="the whole answer is not a plain yes; read back"),
  pa("correction", "office", ["curtain"], "Yes. Actually, no.", [bl]),
  # choices (the robot at the scene's start; candidates in the order offered)
  ch("choice_plain", "yard", CRATES, "The white one.", "crate-2", True),
  ch("choice_plain", "office", ["person-1", "person-2"], "The one in green.", "person-1", True),
  ch("choice_plain", "house", BARRELS, "The red one.", "barrel-3", True),
  ch("choice_plain", "yard", CRATES, "The small red crate.", "crate-1", True),
  ch("choice_ordinal", "yard", CRATES, "The second from the right.", "crate-3", True),
  ch("choice_ordinal", "office", CHAIRS, "The middle one.", "chair-2", True),
  ch("choice_ordinal", "office", CHAIRS, "Third from the left.", "chair-3", True),
  ch("choice_ordinal", "house", BARRELS, "The third blue one from the left.", "barrel-4", True,
     why="blue barrels from the left: barrel-1, barrel-2, barrel-4"),
  ch("choice_ordinal", "house", BARRELS, "The last one on the right.", "barrel-4", True),
  ch("choice_relation", "yard", CRATES, "The one next to the green crate.", "crate-3", True),
  ch("choice_relation", "yard", ["ladder-1", "ladder-2"], "The ladder left of the van.", "ladder-1", True),
  ch("choice_relation", "office", CHAIRS, "The one closest to the big desk.", "chair-3", True),
  ch("choice_relation", "office", ["person-1", "person-2"], "The one on the left of the glass door.", "person-1", True),
  ch("choice_relation", "hangar", PALLETS, "The one behind the roller door.", "pallet-2", True),
  ch("choice_relation", "hangar", ["van-1", "van-2"], "The one nearer the mechanic.", "van-2", True),
  ch("choice_superlative", "hangar", PALLETS, "The biggest pallet.", "pallet-3", True),
  ch("choice_exclusion", "yard", ["worker-1", "worker-2"], "The one that isn't by the stairs.", "worker-1", True),
  ch("choice_exclusion", "yard", ["ladder-1", "ladder-2"], "The other one, not the yellow.", "ladder-2", True),
  ch("choice_exclusion", "yard", CRATES, "Not the red ones, and not the green one.", "crate-2", True),
  ch("choice_exclusion", "hangar", PALLETS, "Neither the nearest nor the biggest.", "pallet-1", True),
  ch("choice_exclusion", "hangar", ["van-1", "van-2"], "Not the white van.", "van-2", True),
  ch("choice_exclusion", "house", BARRELS, "Not the red one.", "ask_again", False,
     why="three blue barrels remain"),
  ch("choice_correction", "house", ["stretcher-1", "stretcher-2"], "The orange stretcher \u2014 no, the grey one.", "stretcher-2", True),
  ch("choice_hedge", "office", CHAIRS, "I think the first one on the left.", "chair-1", False),
  ch("choice_hedge", "hangar", ["van-1", "van-2"], "The black one, I guess.", "van-2", False),
  ch("choice_typo", "hangar", PALLETS, "The pallett on the far right.", "pallet-3", False),
  ch("choice_unclear", "house", ["stretcher-1", "stretcher-2"], "The one with the thing on it.", "ask_again", False),
  ch("choice_unclear", "hangar", PALLETS, "The blue one.", "ask_again", False, why="every pallet is brown"),
  ch("choice_unclear", "house", BARRELS, "The bluest one.", "ask_again", False),
  ch("choice_any", "office", CHAIRS, "Any of them.", "any", True),
  ch("choice_none", "office", CHAIRS, "None of them.", "none", True),
  # replies to a read-back
  cf("confirm", "Yes.", True),
  cf("confirm", "Yes, that's right.", True),
  cf("confirm", "No.", False),
  cf("confirm", "No, the other one.", False),
  cf("confirm", "Hmm, sort of.", None),
  cf("confirm", "Yes, but go slowly.", None),
]

HEADER = {
  "instructions": ("Held-out instructions (issue 30, 5(ii)), written without reading the reader's code. "
    "Scenes are in heldout/scenes. Per case: class, scene, instruction; then either refuse: true, or "
    "targets (object id per navigate step, in order; '*' where the robot must ask, with one_of) and "
    "steps (navigate, pick_up, drop_off, return_to_start, hover, land), seconds (one per hover with a "
    "duration, in order), also_ok (other step lists that are equally right); certain: true when the robot "
    "should fly without a read-back; ask: true when it must ask which object. Frame: the robot starts "
    "south of everything, facing +y; left = smaller x, behind = farther along +y; every case is "
    "unambiguous under both the map-axes and the robot-view reading. See README.md."),
  "answers": ("Held-out answers (issue 30, 5(ii)). passability: one expect per asked object: passable "
    "(only a whole plain typed yes about exactly the asked objects), readback, blocked, unknown (treated "
    "as blocked, and said), ask_again. choice: expect is the chosen id, ask_again, any or none; certain "
    "false when the choice must be read back. confirm: a reply to a read-back: true only for a plain "
    "yes, false for a no, null when unclear. See README.md."),
}

TRUTHS = {
  "yard": {"items": {"medicine": "crate-2", "rope": "crate-3", "radio": "crate-4"},
           "passable": {"gate": True, "net": False, "tarp": True}},
  "office": {"items": {"keys": "desk-2", "laptop": "desk-1"},
             "passable": {"door-1": True, "curtain": True, "window": False, "door-2": True, "paper-screen": True}},
  "house": {"items": {"blanket": "stretcher-2", "mask": "stretcher-1", "water": "barrel-3"},
            "passable": {"smoke": True, "window": False, "sheet": True, "fire": False}},
  "hangar": {"items": {"wrench": "toolbox", "battery": "pallet-2", "propeller": "pallet-3"},
             "passable": {"tarp": True, "roller-door": False, "net": True}},
}

def write(path, about, cases, truths=None):
    lines = ["{", '  "about": %s,' % json.dumps(about, ensure_ascii=False)]
    if truths is not None:
        lines.append('  "truths": %s,' % json.dumps(truths))
    lines.append('  "cases": [')
    lines.append(",\n".join("    " + json.dumps(c, ensure_ascii=False) for c in cases))
    lines.append("  ]\n}\n")
    open(path, "w", encoding="utf-8").write("\n".join(lines))

if __name__ == "__main__":
    write("instructions.json", HEADER["instructions"], INSTRUCTIONS, TRUTHS)
    write("answers.json", HEADER["answers"], ANSWERS)
