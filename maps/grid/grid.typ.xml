<?xml version="1.0" encoding="UTF-8"?>
<types xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/types_file.xsd">
    <!-- urban street: 2 lanes per direction, 50 km/h, 2 m sidewalk on the right -->
    <type id="street" numLanes="2" speed="13.89" priority="2" width="3.2" sidewalkWidth="2.0"/>
</types>
