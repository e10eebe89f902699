# A static obstacle in frame `map` (ENU): a circle or a simple polygon.

uint8 TYPE_CIRCLE=0
uint8 TYPE_POLYGON=1

string id                   # obstacle id, unique within its array
uint8 type                  # TYPE_CIRCLE or TYPE_POLYGON
float64 center_x_m          # circle centre, east [m]
float64 center_y_m          # circle centre, north [m]
float64 radius_m            # circle radius [m] (0 for polygons)
float64[] polygon_x_m       # polygon vertices, east [m], in order, not closed
float64[] polygon_y_m       # polygon vertices, north [m]
