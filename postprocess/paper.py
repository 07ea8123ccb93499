"""The seed paper's §5 results (Figs. 7, 9), to print beside ours. Stresses in MPa."""

CONVENTIONAL = {
    "shaped_max": 320.0, "shaped_average": 140.0,
    "other_max": 195.0, "other_average": 105.0,
    "average_difference": 35.0,
    "main_cracks_shaped": 2, "main_cracks_other": 2,  # Cracks 1-2 and 3-4, at about 60 deg
}
ADAPTIVE = {
    "shaped_max": 380.0, "shaped_average": 160.0,
    "other_max": 350.0, "other_average": 40.0,
    "average_difference": 120.0,
    "main_cracks_shaped": 2, "main_cracks_other": 0,  # Cracks 5-6 only
}
RESULT_TIME = 7e-4  # s: "0.7 ms after detonation"
