# brdfmapd: the HTTP fitting service (added by the service work).
