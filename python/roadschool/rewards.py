"""Rewards for roadschool.Env: a function (previous info, info) -> float, called after each step.

The default, ``driving_score_gain``, is the step's gain of the driving score so far (route
completion so far x the infraction penalty so far, CARLA's rules): route progress earns reward,
an infraction costs the share of the score it takes, and an episode's rewards add up to the
driving score of its record (for an episode that did not crash). Pass another as
``Env(..., reward=fn)``.
"""


def driving_score_gain(previous, info):
    """The step's change of the driving score so far (0-100 over an episode)."""
    return info["driving_score"] - previous["driving_score"]


def progress_minus_infractions(previous, info, infraction_cost=10.0):
    """Route completion gained (percentage points) minus ``infraction_cost`` per infraction event."""
    return (info["route_completion"] - previous["route_completion"]) - infraction_cost * len(info["events"])
