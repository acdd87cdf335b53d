<?xml version="1.0" encoding="UTF-8"?>
<!-- Lane-level connections at every mainline split/merge (no sidewalks on these edges, so lane 0
     is the rightmost driving lane). -->
<connections xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/connections_file.xsd">
    <!-- EBdA: deceleration lane opens for the EB off-ramp at A -->
    <connection from="EB0" to="EB0d" fromLane="0" toLane="0"/>
    <connection from="EB0" to="EB0d" fromLane="0" toLane="1"/>
    <connection from="EB0" to="EB0d" fromLane="1" toLane="2"/>
    <connection from="EB0" to="EB0d" fromLane="2" toLane="3"/>
    <!-- EBxA: off-ramp EBoffA leaves from lane 0 -->
    <connection from="EB0d" to="EBoffA" fromLane="0" toLane="0"/>
    <connection from="EB0d" to="EB1" fromLane="1" toLane="0"/>
    <connection from="EB0d" to="EB1" fromLane="2" toLane="1"/>
    <connection from="EB0d" to="EB1" fromLane="3" toLane="2"/>
    <!-- EBmA: on-ramp EBonA becomes acceleration lane 0 -->
    <connection from="EBonA" to="EB1a" fromLane="0" toLane="0"/>
    <connection from="EB1" to="EB1a" fromLane="0" toLane="1"/>
    <connection from="EB1" to="EB1a" fromLane="1" toLane="2"/>
    <connection from="EB1" to="EB1a" fromLane="2" toLane="3"/>
    <!-- EBtA: acceleration lane 0 of EB1a ends; traffic must merge left before it -->
    <connection from="EB1a" to="EB2" fromLane="1" toLane="0"/>
    <connection from="EB1a" to="EB2" fromLane="2" toLane="1"/>
    <connection from="EB1a" to="EB2" fromLane="3" toLane="2"/>
    <!-- EBdB: deceleration lane opens for the EB off-ramp at B -->
    <connection from="EB2" to="EB2d" fromLane="0" toLane="0"/>
    <connection from="EB2" to="EB2d" fromLane="0" toLane="1"/>
    <connection from="EB2" to="EB2d" fromLane="1" toLane="2"/>
    <connection from="EB2" to="EB2d" fromLane="2" toLane="3"/>
    <!-- EBxB: off-ramp EBoffB leaves from lane 0 -->
    <connection from="EB2d" to="EBoffB" fromLane="0" toLane="0"/>
    <connection from="EB2d" to="EB3" fromLane="1" toLane="0"/>
    <connection from="EB2d" to="EB3" fromLane="2" toLane="1"/>
    <connection from="EB2d" to="EB3" fromLane="3" toLane="2"/>
    <!-- EBmB: on-ramp EBonB becomes acceleration lane 0 -->
    <connection from="EBonB" to="EB3a" fromLane="0" toLane="0"/>
    <connection from="EB3" to="EB3a" fromLane="0" toLane="1"/>
    <connection from="EB3" to="EB3a" fromLane="1" toLane="2"/>
    <connection from="EB3" to="EB3a" fromLane="2" toLane="3"/>
    <!-- EBtB: acceleration lane 0 of EB3a ends; traffic must merge left before it -->
    <connection from="EB3a" to="EB4" fromLane="1" toLane="0"/>
    <connection from="EB3a" to="EB4" fromLane="2" toLane="1"/>
    <connection from="EB3a" to="EB4" fromLane="3" toLane="2"/>
    <!-- WBdB: deceleration lane opens for the WB off-ramp at B -->
    <connection from="WB0" to="WB0d" fromLane="0" toLane="0"/>
    <connection from="WB0" to="WB0d" fromLane="0" toLane="1"/>
    <connection from="WB0" to="WB0d" fromLane="1" toLane="2"/>
    <connection from="WB0" to="WB0d" fromLane="2" toLane="3"/>
    <!-- WBxB: off-ramp WBoffB leaves from lane 0 -->
    <connection from="WB0d" to="WBoffB" fromLane="0" toLane="0"/>
    <connection from="WB0d" to="WB1" fromLane="1" toLane="0"/>
    <connection from="WB0d" to="WB1" fromLane="2" toLane="1"/>
    <connection from="WB0d" to="WB1" fromLane="3" toLane="2"/>
    <!-- WBmB: on-ramp WBonB becomes acceleration lane 0 -->
    <connection from="WBonB" to="WB1a" fromLane="0" toLane="0"/>
    <connection from="WB1" to="WB1a" fromLane="0" toLane="1"/>
    <connection from="WB1" to="WB1a" fromLane="1" toLane="2"/>
    <connection from="WB1" to="WB1a" fromLane="2" toLane="3"/>
    <!-- WBtB: acceleration lane 0 of WB1a ends; traffic must merge left before it -->
    <connection from="WB1a" to="WB2" fromLane="1" toLane="0"/>
    <connection from="WB1a" to="WB2" fromLane="2" toLane="1"/>
    <connection from="WB1a" to="WB2" fromLane="3" toLane="2"/>
    <!-- WBdA: deceleration lane opens for the WB off-ramp at A -->
    <connection from="WB2" to="WB2d" fromLane="0" toLane="0"/>
    <connection from="WB2" to="WB2d" fromLane="0" toLane="1"/>
    <connection from="WB2" to="WB2d" fromLane="1" toLane="2"/>
    <connection from="WB2" to="WB2d" fromLane="2" toLane="3"/>
    <!-- WBxA: off-ramp WBoffA leaves from lane 0 -->
    <connection from="WB2d" to="WBoffA" fromLane="0" toLane="0"/>
    <connection from="WB2d" to="WB3" fromLane="1" toLane="0"/>
    <connection from="WB2d" to="WB3" fromLane="2" toLane="1"/>
    <connection from="WB2d" to="WB3" fromLane="3" toLane="2"/>
    <!-- WBmA: on-ramp WBonA becomes acceleration lane 0 -->
    <connection from="WBonA" to="WB3a" fromLane="0" toLane="0"/>
    <connection from="WB3" to="WB3a" fromLane="0" toLane="1"/>
    <connection from="WB3" to="WB3a" fromLane="1" toLane="2"/>
    <connection from="WB3" to="WB3a" fromLane="2" toLane="3"/>
    <!-- WBtA: acceleration lane 0 of WB3a ends; traffic must merge left before it -->
    <connection from="WB3a" to="WB4" fromLane="1" toLane="0"/>
    <connection from="WB3a" to="WB4" fromLane="2" toLane="1"/>
    <connection from="WB3a" to="WB4" fromLane="3" toLane="2"/>
</connections>
