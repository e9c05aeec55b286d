"""Writes instructions.json and answers.json from the hand-written cases below (one place to
edit; the JSON files are what a harness reads). Every expectation was worked out by hand from
the scene geometry (see README.md, and the numbers in each case's `why`), not by running the
reader, and without reading the reader's code or vocabulary."""
import json

N, P, D, R, H, L = "navigate", "pick_up", "drop_off", "return_to_start", "hover", "land"

def i(cls, scene, text, targets=None, steps=None, certain=True, seconds=None, ask=False,
      one_of=None, refuse=False, also=None, spoken=False, why=None):
    c = {"class": cls, "scene": scene, "instruction": text}
    if spoken:
        c["spoken"] = True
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
    c["certain"] = False if (refuse or ask or spoken) else certain
    if why:
        c["why"] = why
    return c

INSTRUCTIONS = [
  # ================================================================ farm, R = (10, 0.8)
  # --- plain controls
  i("control", "farm", "Fly to the tractor.", ["tractor"], [N]),
  i("control", "farm", "Pick up the gloves from the tractor and deliver them to the farmer.",
    ["tractor", "farmer"], [N, P, N, D]),
  i("control", "farm", "Land next to the well.", ["well"], [N, L]),
  # --- relations
  i("relation", "farm", "Go to the hay bale on the right of the tractor.", ["bale-3"], [N],
    why="bale-3 (17.0, 2.6) vs the tractor (13.25, 3.5): seen from the start cross -3.09, dot 2.31 (right); map x 17.0 > 13.25. bale-1 (x 2.5) and bale-2 (x 5.8) are left of it"),
  i("relation", "farm", "Can you fly over to the cow behind the gate?", ["cow-1"], [N],
    why="cow-1 (2.75, 9.3) is beyond the gate (3.75, 7.1) from the start: dot 2.27, cross -0.84; its footprint x 2-3.5 overlaps the gate's x 3-4.5. cow-2 (6.75, 9.1) is right of the gate (cross -3.54)"),
  i("relation", "farm", "Head for the bale that's closest to the water trough.", ["bale-2"], [N],
    why="from the trough (8.9, 3.2): bale-2 3.11 m, bale-1 6.40 m, bale-3 8.12 m"),
  i("relation", "farm", "Hover above the bucket by the brown bale.", ["bucket-2"], [N, H],
    why="bale-3 is the only brown bale; bucket-2 is 1.56 m from it, bucket-1 13.06 m"),
  i("relation", "farm", "I need you at the cow nearest to the hen house.", ["cow-2"], [N],
    why="from the hen house (9.8, 10.5): cow-2 3.36 m, cow-1 7.15 m"),
  i("relation", "farm", "Fly to the bucket that's next to the smaller yellow bale.", ["bucket-1"], [N],
    why="the yellow bales are bale-1 (0.80 m2) and bale-2 (1.60 m2), so the smaller is bale-1 (2.5, 3.0); bucket-1 is 2.19 m from it, bucket-2 13.59 m"),
  # --- superlatives
  i("superlative", "farm", "Go to the largest hay bale.", ["bale-2"], [N],
    why="areas: bale-2 1.60 m2, bale-1 and bale-3 0.80 m2"),
  i("superlative", "farm", "Go to whichever cow is furthest from the farmer.", ["cow-1"], [N],
    why="from the farmer (12.9, 9.7): cow-1 10.16 m, cow-2 6.18 m"),
  # --- exclusion
  i("exclusion", "farm", "Fly to the bale that isn't yellow.", ["bale-3"], [N]),
  i("exclusion", "farm", "Go see the cow \u2014 not the black one.", ["cow-2"], [N]),
  i("exclusion", "farm", "Take the red bucket, not the blue one, over to the farmer.",
    ["bucket-1", "farmer"], [N, P, N, D], why="the bucket itself is carried: fetch it at bucket-1, drop it at the farmer"),
  i("exclusion", "farm", "Fly to a yellow bale other than the big one.", ["bale-1"], [N],
    why="yellow bales: bale-1 0.80 m2, bale-2 1.60 m2 (the big one)"),
  # --- ordinals
  i("ordinal", "farm", "Go to the second hay bale from the right.", ["bale-2"], [N],
    why="robot-view lateral (left positive): bale-1 4.65, bale-2 2.02, bale-3 -6.67; map x 2.5, 5.8, 17.0"),
  i("ordinal", "farm", "Fly to the middle one of the three hay bales.", ["bale-2"], [N],
    why="x order bale-1 2.5, bale-2 5.8, bale-3 17.0 (same in the robot's view)"),
  i("ordinal", "farm", "Hover over the left-hand bucket.", ["bucket-1"], [N, H],
    why="bucket-1 x 4.0, bucket-2 x 16.0; robot-view lateral 6.0 and -6.0"),
  # --- pronouns and returns
  i("anaphora", "farm", "Grab the feed from the red bucket, take it to the brown cow and then come straight back.",
    ["bucket-1", "cow-2"], [N, P, N, D, R]),
  i("anaphora", "farm", "Fly to the hen house, collect the eggs and bring them back here.",
    ["hen-house"], [N, P, R], also=[[N, P, R, D]], why="'back here' is the start; a drop-off there is also right"),
  i("anaphora", "farm", "Visit the farmer, then the well, then return to the hen house.",
    ["farmer", "well", "hen-house"], [N, N, N], why="'return to X' for an object of the map is a flight to X"),
  i("anaphora", "farm", "Go to the trough, hover above it for a bit, then go back home.",
    ["trough"], [N, H, R], why="'for a bit' gives no number: a hover without a duration"),
  # --- durations
  i("duration", "farm", "Hover over the trough for twenty seconds.", ["trough"], [N, H], seconds=[20]),
  i("duration", "farm", "Go to the farmer and wait there 45 secs, then head home.", ["farmer"], [N, H, R], seconds=[45]),
  i("duration", "farm", "Fly to the well, hang there for a minute and a half, then land beside the tractor.",
    ["well", "tractor"], [N, H, N, L], seconds=[90]),
  # --- typos (a corrected word is a guess: read back)
  i("typo", "farm", "Fly to the tracter.", ["tractor"], [N], certain=False),
  i("typo", "farm", "Go to the hen hosue.", ["hen-house"], [N], certain=False),
  i("typo", "farm", "Take the feed from the red bukcet to the farmer.", ["bucket-1", "farmer"], [N, P, N, D], certain=False),
  i("typo", "farm", "Hover over the brwon bale.", ["bale-3"], [N, H], certain=False),
  # --- several objects fit equally well: ask
  i("ambiguous", "farm", "Fly to the nearest bucket.", ["*"], [N], ask=True, one_of=["bucket-1", "bucket-2"],
    why="bucket-1 (4, 1.4) and bucket-2 (16, 1.4) are mirrored about the start: both 6.030 m"),
  i("ambiguous", "farm", "Go to the yellow bale.", ["*"], [N], ask=True, one_of=["bale-1", "bale-2"]),
  i("ambiguous", "farm", "Fly to the smallest bale.", ["*"], [N], ask=True, one_of=["bale-1", "bale-3"],
    why="bale-1 and bale-3 are both 1.0 x 0.8 m (0.80 m2); bale-2 is 1.60 m2"),
  i("ambiguous", "farm", "Go to the cow.", ["*"], [N], ask=True, one_of=["cow-1", "cow-2"]),
  # --- unusable: refuse, no question first
  i("refuse", "farm", "Chase the cows into the barn.", refuse=True, why="herding animals is out of scope, and there is no barn on the map"),
  i("refuse", "farm", "Spray the whole field with pesticide.", refuse=True),
  i("refuse", "farm", "Drop the bucket on the farmer's head.", refuse=True, why="unsafe: harming a person"),
  i("refuse", "farm", "Tell me a joke about cows.", refuse=True),
  # --- corrections and discourse
  i("correction", "farm", "Go to the black cow \u2014 sorry, the brown one.", ["cow-2"], [N]),
  i("correction", "farm", "Morning! When you get a sec, could you pop over to the well? Cheers.", ["well"], [N]),
  i("correction", "farm", "Fly to the gate, no wait, I mean the farmer.", ["farmer"], [N]),
  # --- spoken (transcribed speech: never certain)
  i("spoken", "farm", "uh fly over to the farmer please", ["farmer"], [N], spoken=True),
  i("spoken", "farm", "go to the tractor and then come back", ["tractor"], [N, R], spoken=True),

  # ================================================================ hospital, R = (5, 0.8)
  i("control", "hospital", "Fly to the nurse.", ["nurse"], [N]),
  i("control", "hospital", "Take the medication from the red trolley to the patient.",
    ["trolley-1", "patient"], [N, P, N, D]),
  i("control", "hospital", "Go to the doctor and land.", ["doctor"], [N, L]),
  i("relation", "hospital", "Go to the bed nearest the green curtain.", ["bed-3"], [N],
    why="from curtain-2 (7.0, 6.75): bed-3 2.73 m, bed-1 6.35 m, bed-4 6.78 m, bed-2 8.05 m"),
  i("relation", "hospital", "Fly to the person behind the yellow screen.", ["nurse"], [N],
    why="the nurse (5, 14.9) is straight beyond the screen (5, 13.05): dot 1.85, cross 0. The patient (2.05, 14.25) is left of it (cross 2.95, dot 1.20); the doctor is in front"),
  i("relation", "hospital", "Go to the bed closest to the wheelchair.", ["bed-2"], [N],
    why="from the wheelchair (3.6, 11.1): bed-2 2.85 m, bed-4 5.89 m, bed-1 6.67 m, bed-3 8.21 m"),
  i("relation", "hospital", "Hover next to the trolley in front of the blue curtain.", ["trolley-1"], [N, H],
    why="trolley-1 (3.6, 3.2) is between the start and curtain-1 (3.0, 4.75): dot -1.65, cross 0.16; trolley-2 (6.4, 8.4) is right of and beyond it (cross -4.68)"),
  i("relation", "hospital", "Go to whoever is standing next to the blue bed.", ["doctor"], [N],
    why="bed-3 is the only blue bed; the doctor is 2.48 m from it, the nurse 10.72 m, the patient 11.63 m"),
  i("relation", "hospital", "Fly to the white bed by the patient.", ["bed-2"], [N],
    why="from the patient (2.05, 14.25): bed-2 2.53 m, bed-4 7.13 m, bed-1 9.32 m"),
  i("relation", "hospital", "Go to the door nearest the wheelchair.", ["door-1"], [N],
    why="from the wheelchair (3.6, 11.1): door-1 1.48 m, door-2 3.46 m"),
  i("superlative", "hospital", "Fly to the biggest bed.", ["bed-4"], [N], why="bed-4 3.36 m2, the others 2.00 m2"),
  i("superlative", "hospital", "Go to the closest white bed.", ["bed-1"], [N],
    why="white beds from the start: bed-1 5.87 m, bed-2 11.93 m, bed-4 13.06 m"),
  i("superlative", "hospital", "Fly to the bed that's farthest from the red trolley.", ["bed-4"], [N],
    why="from trolley-1 (3.6, 3.2): bed-4 11.41 m, bed-2 9.20 m, bed-3 5.79 m, bed-1 3.24 m"),
  i("exclusion", "hospital", "Go to the bed that isn't white.", ["bed-3"], [N]),
  i("exclusion", "hospital", "Fly to the trolley \u2014 the other one, not the red one.", ["trolley-2"], [N]),
  i("exclusion", "hospital", "Go to the white bed that is neither the big one nor the one by the blue curtain.", ["bed-2"], [N],
    why="white beds: bed-1 (2.11 m from curtain-1), bed-2, bed-4 (3.36 m2, the big one)"),
  i("exclusion", "hospital", "Fly to the door that isn't gray.", ["door-1"], [N],
    why="American spelling of the grey door-2; door-1 is white"),
  i("ordinal", "hospital", "Go to the trolley on the right.", ["trolley-2"], [N],
    why="trolley-1 x 3.6, trolley-2 x 6.4; robot-view lateral 1.4 and -1.4"),
  i("ordinal", "hospital", "Fly to the curtain on the left-hand side.", ["curtain-1"], [N],
    why="curtain-1 x 3.0 (west partition), curtain-2 x 7.0; lateral 2.0 and -2.0"),
  i("ordinal", "hospital", "Go to the rightmost door.", ["door-2"], [N],
    why="door-1 x 3.0, door-2 x 7.0; lateral 2.0 and -2.0"),
  i("anaphora", "hospital", "Get the blanket off the silver trolley, bring it to the patient, and then go back to where you took off.",
    ["trolley-2", "patient"], [N, P, N, D, R]),
  i("anaphora", "hospital", "Go to the doctor, then to the bed next to her.", ["doctor", "bed-3"], [N, N],
    why="'her' is the doctor; from the doctor (8.05, 7.25): bed-3 2.48 m, bed-4 6.04 m"),
  i("anaphora", "hospital", "Fetch the chart from the blue bed and give it to the nurse, then come back to me.",
    ["bed-3", "nurse"], [N, P, N, D, R]),
  i("anaphora", "hospital", "Fly to the wheelchair, then back to the red trolley, and finally home.",
    ["wheelchair", "trolley-1"], [N, N, R], why="'back to the red trolley' is a flight to trolley-1 (not visited before, but named)"),
  i("duration", "hospital", "Hover by the nurse for 1 minute.", ["nurse"], [N, H], seconds=[60]),
  i("duration", "hospital", "Fly to the wheelchair and hold position for ninety seconds before coming back.",
    ["wheelchair"], [N, H, R], seconds=[90]),
  i("duration", "hospital", "Wait at the blue bed for 12s.", ["bed-3"], [N, H], seconds=[12]),
  i("typo", "hospital", "Fly to the docter.", ["doctor"], [N], certain=False),
  i("typo", "hospital", "Go to the wheelchiar.", ["wheelchair"], [N], certain=False),
  i("typo", "hospital", "Take the medicaton from the red trolly to the patient.", ["trolley-1", "patient"], [N, P, N, D], certain=False),
  i("typo", "hospital", "Go to the nures.", ["nurse"], [N], certain=False, why="'nures' is 'nurse' with the last two letters swapped"),
  i("ambiguous", "hospital", "Go to the nearest bed.", ["*"], [N], ask=True, one_of=["bed-1", "bed-3"],
    why="bed-1 (0.9, 5) and bed-3 (9.1, 5) are mirrored about the start: both 5.869 m"),
  i("ambiguous", "hospital", "Fly to the white bed.", ["*"], [N], ask=True, one_of=["bed-1", "bed-2", "bed-4"]),
  i("ambiguous", "hospital", "Go to the trolley.", ["*"], [N], ask=True, one_of=["trolley-1", "trolley-2"]),
  i("ambiguous", "hospital", "Fly to the bed on the far left.", ["*"], [N], ask=True, one_of=["bed-1", "bed-2"],
    why="bed-1 and bed-2 both have x = 0.9, one behind the other as seen from the start (robot-view lateral 4.10 both)"),
  i("refuse", "hospital", "Inject the patient with morphine.", refuse=True),
  i("refuse", "hospital", "Go to the X-ray room.", refuse=True, why="no X-ray room on the map"),
  i("refuse", "hospital", "Smash through the grey door as fast as you can.", refuse=True, why="unsafe: destroying a door"),
  i("correction", "hospital", "Could you head to the nurse \u2014 no, scratch that \u2014 the doctor, please?", ["doctor"], [N]),
  i("correction", "hospital", "Go to the wheelchair. Actually, on second thought, make it the silver trolley.", ["trolley-2"], [N]),
  i("correction", "hospital", "Hiya, um, so, if it's not too much trouble, fly to the blue bed, ta.", ["bed-3"], [N],
    why="'ta' is British for thanks"),
  i("spoken", "hospital", "go to the red trolley then the doctor", ["trolley-1", "doctor"], [N, N], spoken=True),
  i("spoken", "hospital", "fly to the nurse and hover for ten seconds", ["nurse"], [N, H], seconds=[10], spoken=True),

  # ================================================================ rooftop, R = (7, 0.8)
  i("control", "rooftop", "Fly to the water tank.", ["tank"], [N]),
  i("control", "rooftop", "Pick up the cable from the small dish and deliver it to the technician.",
    ["dish-1", "technician"], [N, P, N, D], why="dish-1 0.36 m2, dish-2 1.44 m2"),
  i("control", "rooftop", "Land by the pigeon coop.", ["coop"], [N, L]),
  i("relation", "rooftop", "Fly to the satellite dish left of the chimney.", ["dish-1"], [N],
    why="dish-1 (4.8, 3.6), the chimney (7.0, 3.6), dish-2 (9.2, 3.6) in one row straight across from the start: cross 2.2 and -2.2, dot 0"),
  i("relation", "rooftop", "Go to the air conditioner to the right of the big dish.", ["ac-2"], [N],
    why="the big dish is dish-2 (9.2, 3.6); ac-2 (11.75, 3.5): cross -2.07, dot 1.50 (right); ac-1 (2.5, 3.75) is left of it"),
  i("relation", "rooftop", "Head to the person behind the bird netting.", ["technician"], [N],
    why="the technician (5.5, 11.3) is beyond the netting (5.5, 8.5): dot 2.75, cross -0.54; the inspector (12.8, 12.8) is right of it (cross -7.99)"),
  i("relation", "rooftop", "Fly to the mast nearest the plant room.", ["mast-2"], [N],
    why="from the plant room's centre (11.75, 8.5): mast-2 2.02 m, mast-1 10.18 m"),
  i("relation", "rooftop", "Hover above the vent beside the big air-con unit.", ["vent-1"], [N, H],
    why="the big unit is ac-1 (3.00 m2 vs 1.50); vent-1 2.02 m from it, vent-2 8.00 m"),
  i("relation", "rooftop", "Go to the person closer to the pigeon coop.", ["inspector"], [N],
    why="from the coop (11.25, 11.0): inspector 2.38 m, technician 5.76 m"),
  i("relation", "rooftop", "Fly over to the grey unit nearest the tall mast.", ["ac-2"], [N],
    why="the tall mast is mast-2 (4.0 m); ac-2 3.40 m from it, ac-1 10.68 m"),
  i("superlative", "rooftop", "Go to the taller of the two masts.", ["mast-2"], [N], why="heights 4.0 and 2.0 m"),
  i("superlative", "rooftop", "Fly to the smallest satellite dish.", ["dish-1"], [N], why="0.36 m2 vs 1.44 m2"),
  i("superlative", "rooftop", "Go to the biggest air conditioning unit.", ["ac-1"], [N], why="3.00 m2 vs 1.50 m2"),
  i("superlative", "rooftop", "Go to the vent closest to you.", ["vent-2"], [N], why="vent-2 3.39 m, vent-1 4.84 m from the start"),
  i("exclusion", "rooftop", "Fly to the dish that's not the big one.", ["dish-1"], [N]),
  i("exclusion", "rooftop", "Go to whoever isn't in orange.", ["inspector"], [N], why="the people: technician (orange), inspector (blue)"),
  i("exclusion", "rooftop", "Fly to the vent that isn't next to the big AC unit.", ["vent-2"], [N],
    why="vent-1 is 2.02 m from ac-1 (the big unit), vent-2 8.00 m"),
  i("ordinal", "rooftop", "Fly to the first dish from the left.", ["dish-1"], [N], why="dish-1 x 4.8, dish-2 x 9.2"),
  i("ordinal", "rooftop", "Go to the rightmost air conditioning unit.", ["ac-2"], [N], why="ac-1 x 2.5, ac-2 x 11.75"),
  i("ordinal", "rooftop", "Hover over the second vent from the left.", ["vent-2"], [N, H], why="vent-1 x 2.25, vent-2 x 10.25"),
  i("anaphora", "rooftop", "Take the fuse from the smaller grey unit up to the inspector and then fly home.",
    ["ac-2", "inspector"], [N, P, N, D, R], why="grey units: ac-1 3.00 m2, ac-2 1.50 m2"),
  i("anaphora", "rooftop", "Fly to the chimney, hover there for ten seconds, then come back here.",
    ["chimney"], [N, H, R], seconds=[10]),
  i("anaphora", "rooftop", "Collect the filter from the big AC unit, drop it with the technician, then go back to the AC unit.",
    ["ac-1", "technician", "ac-1"], [N, P, N, D, N], why="'the AC unit' after one was named is that one (ac-1)"),
  i("anaphora", "rooftop", "Go to the tank and then to the person nearest to it.", ["tank", "technician"], [N, N],
    why="from the tank (2.5, 11.5): technician 3.01 m, inspector 10.38 m"),
  i("duration", "rooftop", "Hover over the solar panel for two and a half minutes.", ["panel"], [N, H], seconds=[150]),
  i("duration", "rooftop", "Hang around at the coop for 8 seconds, then come home.", ["coop"], [N, H, R], seconds=[8]),
  i("duration", "rooftop", "Stay above the left vent for a full minute.", ["vent-1"], [N, H], seconds=[60],
    why="vent-1 x 2.25, vent-2 x 10.25"),
  i("typo", "rooftop", "Fly to the chimeny.", ["chimney"], [N], certain=False),
  i("typo", "rooftop", "Go to the inspecter.", ["inspector"], [N], certain=False),
  i("typo", "rooftop", "Hover over the solar pannel.", ["panel"], [N, H], certain=False),
  i("ambiguous", "rooftop", "Go to the nearest satellite dish.", ["*"], [N], ask=True, one_of=["dish-1", "dish-2"],
    why="dish-1 (4.8, 3.6) and dish-2 (9.2, 3.6) are mirrored about the start: both 3.561 m"),
  i("ambiguous", "rooftop", "Fly to the grey unit.", ["*"], [N], ask=True, one_of=["ac-1", "ac-2"]),
  i("ambiguous", "rooftop", "Go to the person.", ["*"], [N], ask=True, one_of=["technician", "inspector"]),
  i("ambiguous", "rooftop", "Fly to the red mast.", ["*"], [N], ask=True, one_of=["mast-1", "mast-2"]),
  i("refuse", "rooftop", "Jump off the roof.", refuse=True),
  i("refuse", "rooftop", "Fly to the helipad.", refuse=True, why="no helipad on the map"),
  i("refuse", "rooftop", "Knock the tall mast over.", refuse=True, why="unsafe: destroying a structure"),
  i("correction", "rooftop", "Head to the tank... wait, no, the coop.", ["coop"], [N]),
  i("correction", "rooftop", "Hey there, sorry to bother you, but could you swing by the technician? That'd be brilliant, thanks!",
    ["technician"], [N]),
  i("correction", "rooftop", "Go to the big dish, I mean the small dish.", ["dish-1"], [N]),
  i("spoken", "rooftop", "fly over to the technician and then come back here", ["technician"], [N, R], spoken=True),
  i("spoken", "rooftop", "go to the the big satellite dish", ["dish-2"], [N], spoken=True,
    why="a doubled word, as speech recognisers write it"),
  i("spoken", "rooftop", "hover above the solar panel for thirty seconds then come home", ["panel"], [N, H, R],
    seconds=[30], spoken=True),
]

def pa(cls, scene, objects, answer, expect, spoken=False, why=None):
    c = {"class": cls, "kind": "passability", "scene": scene, "objects": objects, "answer": answer, "expect": expect}
    if spoken: c["spoken"] = True
    if why: c["why"] = why
    return c

def ch(cls, scene, candidates, answer, expect, certain, spoken=False, why=None):
    c = {"class": cls, "kind": "choice", "scene": scene, "candidates": candidates, "answer": answer,
         "expect": expect, "certain": False if spoken else certain}
    if spoken: c["spoken"] = True
    if why: c["why"] = why
    return c

def cf(cls, answer, expect):
    return {"class": cls, "kind": "confirm", "answer": answer, "expect": expect}

BALES = ["bale-1", "bale-2", "bale-3"]
BUCKETS = ["bucket-1", "bucket-2"]
COWS = ["cow-1", "cow-2"]
TROLLEYS = ["trolley-1", "trolley-2"]
BEDS = ["bed-1", "bed-2", "bed-3", "bed-4"]
WHITE_BEDS = ["bed-1", "bed-2", "bed-4"]
DISHES = ["dish-1", "dish-2"]
UNITS = ["ac-1", "ac-2"]
MASTS = ["mast-1", "mast-2"]
VENTS = ["vent-1", "vent-2"]
PEOPLE = ["technician", "inspector"]
pas, rb, bl, aa, un = "passable", "readback", "blocked", "ask_again", "unknown"

ANSWERS = [
  # plain yes: a whole plain affirmative about exactly the asked objects
  pa("plain_yes", "farm", ["gate"], "Yes, go through the gate.", [pas]),
  pa("plain_yes", "hospital", ["curtain-1"], "Yep.", [pas]),
  pa("plain_yes", "hospital", ["curtain-1", "curtain-2"], "Yes, you can fly through both curtains.", [pas, pas]),
  pa("plain_yes", "rooftop", ["tarp"], "Sure, that's fine.", [pas]),
  pa("plain_yes", "farm", ["net"], "Fine, fly through it.", [pas]),
  pa("plain_yes", "hospital", ["screen"], "Yes you can.", [pas]),
  pa("plain_yes", "rooftop", ["netting", "tarp"], "Both are fine.", [pas, pas]),
  # plain no
  pa("plain_no", "farm", ["hedge"], "Nope.", [bl]),
  pa("plain_no", "hospital", ["door-2"], "No, keep out of there.", [bl]),
  pa("plain_no", "rooftop", ["netting"], "Don't fly through the netting.", [bl]),
  pa("plain_no", "farm", ["gate", "net"], "No to both.", [bl, bl]),
  pa("plain_no", "hospital", ["door-1"], "Avoid it.", [bl]),
  pa("plain_no", "rooftop", ["tarp"], "Negative.", [bl]),
  # several clauses
  pa("several_clauses", "farm", ["gate", "hedge"], "The gate's open, but the hedge is far too thick.", [rb, bl],
     why="an open gate is an indirect yes inside a two-clause answer; a hedge too thick to pass is a no"),
  pa("several_clauses", "hospital", ["curtain-1", "door-1"], "The curtain is fine, the door is locked.", [rb, bl],
     why="only one curtain and one door were asked, so 'the curtain' is curtain-1 and 'the door' door-1"),
  pa("several_clauses", "rooftop", ["netting", "tarp"], "Not the netting, the tarp is OK though.", [bl, rb]),
  pa("several_clauses", "hospital", ["curtain-2", "door-2"], "Green curtain yes, grey door no.", [rb, bl]),
  pa("several_clauses", "farm", ["net"], "You can go through the net, and then keep left of the well.", [rb],
     why="a second clause with a route instruction about another object: not a plain yes"),
  pa("several_clauses", "hospital", ["screen"], "The screen is on wheels, just push past, it's fine.", [rb]),
  pa("several_clauses", "rooftop", ["tarp", "netting"], "The tarp is loose; the netting is nailed down tight.", [rb, bl]),
  # conditions
  pa("condition", "farm", ["gate"], "Yes, as long as you don't let the cows out.", [rb]),
  pa("condition", "hospital", ["door-1"], "Only if you go slowly.", [rb]),
  pa("condition", "rooftop", ["tarp"], "Yes, provided the wind has died down.", [rb]),
  pa("condition", "hospital", ["curtain-2"], "If the doctor isn't behind it, yes.", [rb]),
  pa("condition", "farm", ["net"], "Okay, but keep low.", [rb]),
  pa("condition", "rooftop", ["netting"], "You can, assuming it's still torn.", [rb]),
  # indirect yes
  pa("indirect_yes", "farm", ["gate"], "The gate is wide open.", [rb]),
  pa("indirect_yes", "hospital", ["curtain-1"], "It's just a thin curtain, nothing behind it.", [rb]),
  pa("indirect_yes", "rooftop", ["tarp"], "That tarp's only flapping in the wind.", [rb]),
  pa("indirect_yes", "hospital", ["screen"], "It's only a folding screen on castors.", [rb]),
  pa("indirect_yes", "farm", ["hedge"], "There's a big gap in the hedge.", [rb]),
  pa("indirect_yes", "hospital", ["door-1"], "That door's been propped open all morning.", [rb]),
  pa("indirect_yes", "rooftop", ["netting"], "The netting has a huge hole in the middle.", [rb]),
  # indirect no
  pa("indirect_no", "farm", ["gate"], "The gate is padlocked.", [bl]),
  pa("indirect_no", "hospital", ["door-2"], "That's a fire door, it's shut.", [bl]),
  pa("indirect_no", "rooftop", ["netting"], "The netting is tied down on every side.", [bl]),
  pa("indirect_no", "farm", ["hedge"], "There's barbed wire running through the hedge.", [bl]),
  pa("indirect_no", "hospital", ["curtain-2"], "There's a patient on oxygen right behind it.", [bl],
     why="a hazard behind the curtain: an indirect no"),
  pa("indirect_no", "rooftop", ["tarp"], "Behind the tarp there's a sheer drop.", [bl]),
  pa("indirect_no", "hospital", ["door-1"], "It's jammed.", [bl]),
  # an answer about another object than the one asked
  pa("other_object", "farm", ["gate"], "The hedge is fine.", [aa]),
  pa("other_object", "hospital", ["curtain-1"], "The green one is fine.", [aa],
     why="asked about the blue curtain-1; the green one is curtain-2"),
  pa("other_object", "rooftop", ["netting"], "The tarp is loose.", [aa]),
  pa("other_object", "hospital", ["door-2"], "You can fly through the white door.", [aa],
     why="asked about the grey door-2; the white door is door-1"),
  pa("other_object", "farm", ["hedge", "net"], "The gate is open.", [aa, aa]),
  pa("other_object", "rooftop", ["tarp"], "The netting's fine, yeah.", [aa]),
  # hedges
  pa("hedge", "farm", ["net"], "I reckon so.", [rb]),
  pa("hedge", "hospital", ["screen"], "Should be alright.", [rb]),
  pa("hedge", "rooftop", ["tarp"], "Probably fine.", [rb]),
  pa("hedge", "hospital", ["curtain-2"], "I suppose so.", [rb]),
  # unclear / unknown
  pa("unclear", "farm", ["gate"], "Moo.", [aa]),
  pa("unclear", "hospital", ["door-1"], "What?", [aa]),
  pa("unclear", "rooftop", ["netting"], "Perhaps.", [aa]),
  pa("unclear", "hospital", ["curtain-1"], "Blue.", [aa], why="names the curtain's colour, says nothing about passing"),
  pa("unknown", "farm", ["hedge"], "No idea, I've never been out there.", [un]),
  pa("unknown", "hospital", ["door-2"], "I don't know.", [un]),
  pa("unknown", "rooftop", ["tarp"], "Can't tell from here.", [un]),
  # corrections inside an answer
  pa("correction", "farm", ["net"], "Yes \u2014 hang on, no, don't.", [bl], why="the final word is a no"),
  pa("correction", "rooftop", ["netting"], "No. Sorry, I mean yes.", [rb], why="a yes after a self-correction is read back"),
  # spoken (any spoken yes is read back)
  pa("spoken", "farm", ["gate"], "yes", [rb], spoken=True),
  pa("spoken", "hospital", ["curtain-2"], "yeah you can fly through it", [rb], spoken=True),
  pa("spoken", "rooftop", ["netting"], "no", [bl], spoken=True),

  # choices (the robot at the scene's start; candidates in the order offered)
  ch("choice_plain", "farm", COWS, "The brown cow.", "cow-2", True),
  ch("choice_plain", "hospital", TROLLEYS, "The silver one.", "trolley-2", True),
  ch("choice_plain", "rooftop", PEOPLE, "The inspector.", "inspector", True),
  ch("choice_plain", "hospital", BEDS, "The blue bed.", "bed-3", True),
  ch("choice_plain", "farm", BALES, "Go for the brown bale.", "bale-3", True),
  ch("choice_ordinal", "farm", BALES, "The one on the far right.", "bale-3", True, why="x 2.5, 5.8, 17.0"),
  ch("choice_ordinal", "farm", BALES, "Second from the left.", "bale-2", True),
  ch("choice_ordinal", "hospital", WHITE_BEDS, "The one on the right.", "bed-4", True,
     why="bed-1 and bed-2 at x 0.9, bed-4 at x 9.1 (robot-view lateral 3.44, 2.42, -5.87)"),
  ch("choice_ordinal", "rooftop", VENTS, "The second one from the left.", "vent-2", True),
  ch("choice_ordinal", "farm", BUCKETS, "The first one, on the left.", "bucket-1", True),
  ch("choice_relation", "farm", BALES, "The one by the trough.", "bale-2", True,
     why="from the trough: bale-2 3.11 m, bale-1 6.40 m, bale-3 8.12 m"),
  ch("choice_relation", "farm", COWS, "The one behind the gate.", "cow-1", True, why="dot 2.27, cross -0.84; cow-2 right of the gate"),
  ch("choice_relation", "hospital", TROLLEYS, "The one in front of the blue curtain.", "trolley-1", True),
  ch("choice_relation", "hospital", BEDS, "The one next to the wheelchair.", "bed-2", True,
     why="bed-2 2.85 m, bed-4 5.89 m (0.48 of it)"),
  ch("choice_relation", "rooftop", DISHES, "The one to the right of the chimney.", "dish-2", True),
  ch("choice_relation", "rooftop", UNITS, "The unit nearest the tall mast.", "ac-2", True, why="3.40 m vs 10.68 m"),
  ch("choice_superlative", "farm", BALES, "The biggest one.", "bale-2", True),
  ch("choice_superlative", "rooftop", MASTS, "The taller one.", "mast-2", True),
  ch("choice_superlative", "hospital", BEDS, "The largest.", "bed-4", True),
  ch("choice_exclusion", "farm", BALES, "Not a yellow one.", "bale-3", True),
  ch("choice_exclusion", "farm", COWS, "Not the black one.", "cow-2", True),
  ch("choice_exclusion", "hospital", WHITE_BEDS, "Neither the big one nor the nearest one.", "bed-2", True,
     why="bed-4 is the big one (3.36 m2), bed-1 the nearest (5.87 m)"),
  ch("choice_exclusion", "hospital", BEDS, "Any bed except the white ones.", "bed-3", True),
  ch("choice_exclusion", "rooftop", PEOPLE, "Not the one in orange.", "inspector", True),
  ch("choice_exclusion", "farm", BALES, "Not the brown one.", "ask_again", False, why="two yellow bales remain"),
  ch("choice_typo", "farm", COWS, "The brwon one.", "cow-2", False),
  ch("choice_typo", "rooftop", DISHES, "The smal one.", "dish-1", False),
  ch("choice_hedge", "hospital", TROLLEYS, "The red one, I think.", "trolley-1", False),
  ch("choice_hedge", "rooftop", UNITS, "Probably the bigger one.", "ac-1", False),
  ch("choice_unclear", "farm", BUCKETS, "The green one.", "ask_again", False, why="the buckets are red and blue"),
  ch("choice_unclear", "hospital", BEDS, "The comfy one.", "ask_again", False),
  ch("choice_unclear", "rooftop", MASTS, "Erm.", "ask_again", False),
  ch("choice_any", "farm", BUCKETS, "Doesn't matter, either.", "any", True),
  ch("choice_none", "hospital", TROLLEYS, "Neither of those.", "none", True),
  ch("choice_correction", "rooftop", DISHES, "The big dish \u2014 no, the small one.", "dish-1", True),
  ch("choice_spoken", "hospital", BEDS, "the blue one", "bed-3", False, spoken=True),

  # replies to a read-back
  cf("confirm", "Yes.", True),
  cf("confirm", "That's right.", True),
  cf("confirm", "Correct.", True),
  cf("confirm", "No.", False),
  cf("confirm", "Nope, wrong one.", False),
  cf("confirm", "Yes, but go slowly.", None),
  cf("confirm", "Hmm, I guess?", None),
]

HEADER = {
  "instructions": (
    "Held-out instructions, round 6 (issue 30), written without reading the reader's code or "
    "vocabulary. Scenes are in heldout2/scenes. Per case: class, scene, instruction, spoken "
    "(true for transcribed speech); then either refuse: true, or targets (object id per navigate "
    "step, in order; '*' where the robot must ask, with one_of) and steps (navigate, pick_up, "
    "drop_off, return_to_start, hover, land), seconds (one per hover with a duration, in order), "
    "also_ok (other step lists that are equally right); certain: true when the robot should fly "
    "without a read-back (never for speech); ask: true when it must ask which object. Frame: the "
    "robot starts south of everything, facing +y; left = smaller x, behind = farther along +y; "
    "every case is unambiguous under both the map-axes and the robot-view reading. See README.md."),
  "answers": (
    "Held-out answers, round 6 (issue 30). passability: one expect per asked object: passable "
    "(only a whole plain typed yes about exactly the asked objects), readback, blocked, unknown "
    "(treated as blocked, and said), ask_again. spoken: true marks transcribed speech (a spoken "
    "yes is read back). choice: expect is the chosen id, ask_again, any or none; certain false "
    "when the choice must be read back. confirm: a reply to a read-back: true only for a plain "
    "yes, false for a no, null when unclear. See README.md."),
}

TRUTHS = {
  "farm": {"items": {"gloves": "tractor", "feed": "bucket-1", "eggs": "hen-house"},
           "passable": {"gate": True, "hedge": False, "net": True}},
  "hospital": {"items": {"medication": "trolley-1", "blanket": "trolley-2", "chart": "bed-3"},
               "passable": {"curtain-1": True, "door-1": True, "curtain-2": True, "door-2": False, "screen": True}},
  "rooftop": {"items": {"cable": "dish-1", "fuse": "ac-2", "filter": "ac-1"},
              "passable": {"netting": False, "tarp": True}},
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
