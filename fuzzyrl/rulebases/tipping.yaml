# yaml-language-server: $schema=../schema/rulebase.schema.json
#
# The classic tipping problem, as in scikit-fuzzy's "Fuzzy Control Systems: The Tipping Problem"
# tutorial: rate the food quality and the service from 0 to 10, get a tip of 0-25 %.
# scikit-fuzzy's variable "quality" is called "food" here; its automf(3) labels are written out.
# With food 6.5 and service 9.8 scikit-fuzzy computes a tip of 19.85 %.
name: tipping
description: two-input Mamdani controller (food, service -> tip), scikit-fuzzy's tutorial
inputs:
  food:
    range: [0, 10]              # quality of the food, 0 (bad) to 10 (excellent)
    terms:
      poor: triangle 0 0 5
      average: triangle 0 5 10
      good: triangle 5 10 10
  service:
    range: [0, 10]              # quality of the service
    terms:
      poor: triangle 0 0 5
      average: triangle 0 5 10
      good: triangle 5 10 10
outputs:
  tip:
    range: [0, 25]              # percent of the bill
    default: 12.5               # returned (and reported) when no rule fires
    terms:
      low: triangle 0 0 13
      medium: triangle 0 13 25
      high: triangle 13 25 25
operators:
  conjunction: min
  disjunction: max
  implication: min              # clip the consequent at the rule strength
  aggregation: max
  defuzzifier: centroid
  resolution: 26                # scikit-fuzzy's universe np.arange(0, 26, 1)
rules:
  - if food is poor or service is poor then tip is low
  - if service is average then tip is medium
  - if service is good or food is good then tip is high
