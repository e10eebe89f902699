# COLREGs assessment of one target by the own ship (Sun et al. 2018, Sect. IV).

uint8 SITUATION_SF=0        # safe: no risk by eq. (13), or opening
uint8 SITUATION_HO=1        # head-on, Rule 14
uint8 SITUATION_OT=2        # overtaking, Rule 13
uint8 SITUATION_LCS=3       # crossing from the left (port), Rules 15 and 17: own ship stands on
uint8 SITUATION_RCS=4       # crossing from the right (starboard), Rule 15: own ship gives way

uint8 ROLE_NONE=0
uint8 ROLE_GIVE_WAY=1
uint8 ROLE_STAND_ON=2

string target_id
uint8 situation             # one of SITUATION_*
uint8 role                  # one of ROLE_*
bool risk                   # collision risk by eq. (13)
float64 dcpa_m              # signed DCPA, eq. (11): > 0 target passes ahead of the bow [m]
float64 tcpa_s              # TCPA, eq. (12): < 0 once past the CPA [s]
float64 range_m             # current centre distance [m]
float64 bearing_rad         # relative bearing of the target, clockwise from own bow, [0, 2 pi) [rad]
